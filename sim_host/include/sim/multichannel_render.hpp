// SPDX-License-Identifier: MIT
#pragma once
// The multichannel site renderer: what each microphone of a robot's array hears of a site
// (SiteScene). Every propagation path of every point source with its exact delay |image - mic|
// / c (a fractional, time-varying delay as the robot moves) and 1 / r spreading; the diffuse
// reverberant tail; the background noise, scaled to the scene's SNR. Pure functions, no I/O,
// deterministic per scene.
#include <cstddef>
#include <vector>

#include "sim/diffuse_field.hpp"
#include "sim/site_scene.hpp"

namespace sim {

/// One path of a point source as an image source: the source itself, or its mirror image in
/// the ground, a wall, or a wall and then the ground.
struct ImageSource {
    double xM = 0.0;
    double yM = 0.0;
    double zM = 0.0;    ///< height; negative for a ground image
    double gain = 1.0;  ///< product of the reflection coefficients on the path (1: direct)
};

/// The direct path, the ground image (if groundReflection > 0), and per wall its image and
/// that image's ground image. A wall with the source on its far side reflects nothing.
[[nodiscard]] std::vector<ImageSource> imageSources(const PointSource& source, const SiteAcoustics& acoustics);

/// The source at each microphone (mics in the robot frame, at micHeightM) from t = 0:
/// sample n of channel m = sum over images of gain / r * s(t_n - r / c), r the 3-D distance
/// from the image to the microphone at t_n = n / rateHz (exact: a still medium and a source at
/// rest, so the receiver's motion needs no far-field or small-speed approximation), s read
/// between samples by FractionalDelay.
[[nodiscard]] Channels renderPaths(const PointSource& source, const std::vector<Vec2>& mics, const RobotMotion& robot,
                                   const SiteAcoustics& acoustics, int rateHz, std::size_t samples);

/// The longest path of the source [m] to any point within radiusM of the robot's start (the
/// lead a source signal needs when the array stays within that radius).
[[nodiscard]] double longestPathM(const PointSource& source, const SiteAcoustics& acoustics, const Pose& start,
                                  double radiusM);

/// Mean square over every channel and sample.
[[nodiscard]] double power(const Channels& channels);

struct SiteRender {
    Channels target;                     ///< the target's paths and tail, at their level in the mix
    Channels noise;                      ///< diffuse background, interferers (paths and tails) and sensor noise
    std::vector<float> interleaved;      ///< target + noise, one value per microphone per frame
    double snrDb = 0.0;                  ///< measured: target over noise power, all channels, full band
    double directToReverberantDb = 0.0;  ///< the target's paths over its tail (inf: no tail)
};

/// Renders the scene. The noise parts get their shares of the noise power (interferers,
/// sensor, the rest diffuse), and the noise as a whole the level that makes the measured SNR
/// the scene's; the mix is then scaled to outputRms.
[[nodiscard]] SiteRender renderSite(const SiteScene& scene);

}  // namespace sim
