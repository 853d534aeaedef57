// SPDX-License-Identifier: MIT
#pragma once
// Monte Carlo of the bearing estimator on rendered sites: per trial a random jackhammer
// position, robot pose (and motion), site acoustics and SNR, rendered for the array
// (multichannel_render.hpp), quantised to int16 as the microphone port delivers it, fed
// through earshot::audio::BearingEstimator in 10 ms frames, and the last estimate compared
// with the true bearing. Trial t depends only on (seed, t): results do not depend on --jobs.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sim/site_scene.hpp"

namespace sim {

struct BearingStudyOptions {
    int trials = 1000;
    int mics = 4;            ///< 2, 3 or 4 (arrayLayout)
    double spacingM = 0.10;  ///< side of the square or triangle, length of the pair
    int sampleRateHz = 16000;
    double snrMinDb = 0.0;  ///< SNR uniform in [snrMinDb, snrMaxDb], full band
    double snrMaxDb = 10.0;
    double seconds = 2.0;  ///< of audio per trial; the estimate at its end is scored
    std::uint64_t seed = 1;
    double distanceMinM = 3.0;  ///< source distance from the robot, uniform
    double distanceMaxM = 30.0;
    double maxSpeedMps = 0.0;      ///< robot speed uniform in [0, max]
    double maxYawRateRadps = 0.0;  ///< turn rate uniform in [-max, max]
    double generatorShare = 0.0;   ///< > 0: a generator at a random place takes this share of the noise
    /// Not empty: a recording (mono, at sampleRateHz, any level) replaces the synthetic
    /// jackhammer, looped from a random offset per trial.
    std::vector<double> sourceSignal;
    std::string sourceName;  ///< for the report
    int jobs = 0;            ///< worker threads (0: all cores)
};

/// Microphones in the robot frame, centred on its origin: 4, a square of side spacing (the
/// estimator's default order: front-left, rear-left, rear-right, front-right); 3, an
/// equilateral triangle of side spacing with a vertex forward; 2, a pair across the robot
/// (left, right), whose ambiguity is front/back.
[[nodiscard]] std::vector<Vec2> arrayLayout(int mics, double spacingM);

/// One line if the options cannot run (naming the flag), else empty.
[[nodiscard]] std::string checkBearingOptions(const BearingStudyOptions& options);

struct BearingTrial {
    int trial = 0;
    std::uint64_t seed = 0;
    // The draw.
    double distanceM = 0.0;       ///< source from the array centre at the end of the trial
    double trueBearingRad = 0.0;  ///< robot frame at the end of the trial
    double snrDb = 0.0;           ///< measured full band
    double bandSnrDb = 0.0;       ///< measured in the estimator's band (channel 0)
    double directToReverberantDb = 0.0;
    int walls = 0;
    double speedMps = 0.0;
    double yawRateRadps = 0.0;
    int clippedSamples = 0;  ///< int16 saturations
    double generatorBearingRad =
        std::numeric_limits<double>::quiet_NaN();  ///< the generator's true bearing at the end (NaN: none)
    // The estimate.
    bool valid = false;
    bool ambiguous = false;
    double bearingRad = 0.0;
    double mirrorBearingRad = 0.0;
    double confidence = 0.0;
    std::uint32_t updates = 0;
    double errorDeg = 180.0;      ///< |wrap(bearing - truth)|; 180 when no valid estimate
    double bestErrorDeg = 180.0;  ///< ambiguous: the nearer of bearing and mirror; else errorDeg
    bool mirrorNearer = false;    ///< ambiguous: the mirror was nearer the truth than the bearing
};

struct ErrorStats {
    int count = 0;
    double medianDeg = 0.0;
    double p90Deg = 0.0;  ///< nearest rank
    double maxDeg = 0.0;
};

/// Median (mean of the two middle values for an even count), p90 (nearest rank) and max.
[[nodiscard]] ErrorStats errorStats(std::vector<double> errorsDeg);

inline constexpr double kConfidentAbove = 0.5;

struct BearingSummary {
    int trials = 0;
    int invalid = 0;  ///< trials without a valid estimate at the end (scored 180 deg)
    bool ambiguous = false;
    ErrorStats all;
    double confidentFraction = 0.0;  ///< share of trials with confidence > kConfidentAbove
    ErrorStats confident;            ///< the error over those trials
    // Ambiguous arrays: the nearer of bearing and mirror, and how often that was the mirror.
    ErrorStats best;
    ErrorStats bestConfident;
    int mirrorNearer = 0;
};

[[nodiscard]] BearingSummary summarise(const std::vector<BearingTrial>& trials);

struct BearingStudyResult {
    BearingStudyOptions options;
    std::vector<BearingTrial> trials;
    BearingSummary summary;
    double seconds = 0.0;  ///< wall time of the run
};

/// Renders and scores trial `trial` of the study.
[[nodiscard]] BearingTrial runBearingTrial(const BearingStudyOptions& options, int trial);

/// Every trial on options.jobs threads, then the summary. False with a one-line error only
/// if the options fail checkBearingOptions.
[[nodiscard]] bool runBearingStudy(const BearingStudyOptions& options, BearingStudyResult& out, std::string& error);

/// The JSON document: settings, summary, and one record per trial.
[[nodiscard]] std::string bearingJson(const BearingStudyResult& result);

/// The human-readable report (a few lines).
[[nodiscard]] std::string bearingReport(const BearingStudyResult& result);

}  // namespace sim
