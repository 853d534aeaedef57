// SPDX-License-Identifier: MIT
#pragma once
// What the multichannel site renderer renders: microphones on a (possibly moving) robot, point
// sources with their signals, the site's acoustics (ground, walls, a diffuse reverberant tail)
// and its background noise. World frame: x, y on the ground [m]; heights above the ground [m].
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sim {

struct Vec2 {
    double x = 0.0;
    double y = 0.0;
};

struct Pose {
    double xM = 0.0;
    double yM = 0.0;
    double thetaRad = 0.0;  ///< heading, counter-clockwise from world +x
};

/// The robot from its pose at t = 0 as a unicycle at constant speed and turn rate.
struct RobotMotion {
    Pose start;
    double speedMps = 0.0;
    double yawRateRadps = 0.0;
};

/// The pose at time tS (exact arc).
[[nodiscard]] Pose poseAt(const RobotMotion& motion, double tS);

/// A point in the robot frame (x forward, y left) to the world frame at `pose`.
[[nodiscard]] Vec2 toWorld(const Pose& pose, Vec2 robotPoint);

/// A radiating point: its signal is the pressure 1 m away, and sample j leaves the source at
/// t = (j - leadSamples) / rate, so the audio heard from t = 0 on was emitted up to
/// leadSamples earlier (leadSamples must cover the longest path; before it the source is silent).
struct PointSource {
    std::vector<double> signal;
    std::size_t leadSamples = 0;
    Vec2 positionM;
    double heightM = 0.5;
};

/// An infinite vertical reflecting plane {p : normal . p = offsetM}, normal a unit vector; the
/// sources and the robot stay on the side normal . p < offsetM.
struct ReflectingWall {
    Vec2 normal{1.0, 0.0};
    double offsetM = 10.0;
    double reflection = 0.5;  ///< pressure reflection coefficient, frequency independent
};

struct SiteAcoustics {
    double speedOfSoundMps = 343.0;
    double micHeightM = 0.5;
    double groundReflection = 0.0;  ///< of the ground's image sources (0: no ground reflection)
    std::vector<ReflectingWall> walls;
    /// Diffuse tail (diffuse_field.hpp): the source convolved with exponentially decaying
    /// noise (60 dB in rt60S) from tailStartS after the direct sound, with as much power as the
    /// direct sound has at criticalDistanceM from the source (0: no tail).
    double criticalDistanceM = 0.0;
    double rt60S = 0.5;
    double tailStartS = 0.01;
};

/// Site background: a diffuse field with a pink spectrum, 1 / max(f, pinkCornerHz)
/// (diffuse_field.hpp), interfering point sources (a generator), and independent sensor noise
/// per microphone (white).
struct SiteNoise {
    double pinkCornerHz = 100.0;
    std::vector<PointSource> interferers;
    double interfererShare = 0.0;  ///< of the noise power, all interferers (their tails included)
    double sensorShare = 0.05;     ///< of the noise power
};

struct SiteScene {
    int sampleRateHz = 16000;
    std::size_t samples = 32000;  ///< per channel, from t = 0
    std::vector<Vec2> mics;       ///< robot frame, 1..8
    RobotMotion robot;
    SiteAcoustics acoustics;
    PointSource target;  ///< the jackhammer
    SiteNoise noise;
    double snrDb = 10.0;      ///< target power over noise power at the microphones, full band
    double outputRms = 0.05;  ///< RMS of the mix (target + noise) over every channel
    std::uint64_t seed = 1;   ///< tail, diffuse noise and sensor noise
};

}  // namespace sim
