// SPDX-License-Identifier: MIT
#pragma once
// The audio risk z seen by each control tick. The audio does not depend on the robot, so it is
// analysed once per run: the chosen detector runs over the whole signal (a file from its offset,
// or a generated on/off timeline rendered as a synthetic jackhammer), and tick k at t_k = k*period
// gets the state of the latest hop that ends at or before t_k: exactly what the control loop's
// AudioRisk stage would hold at that tick with audio arriving in real time (tested in tests/sim).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim/scenario.hpp"

namespace sim {

enum class DetectorKind { Paper, Robust };

[[nodiscard]] const char* detectorName(DetectorKind kind);

struct HopCue {
    double endS = 0.0;  ///< hop end, simulated time
    float snrDb = 0.0f;
    float periodicity = 0.0f;
    float impulsiveness = 0.0f;
    float score = 0.0f;
    std::uint8_t state = 0;
    std::uint8_t fault = 0;
};

struct RiskTimeline {
    std::vector<float> zAtTick;                       ///< z for ticks 0..ticks
    std::vector<std::uint8_t> faultedAtTick;          ///< 1: audio path faulted at the tick (empty: never)
    std::vector<HopCue> hops;                         ///< detector cues (empty without a detector)
    std::vector<std::pair<double, double>> truthOnS;  ///< generated ON intervals (timeline audio)
    std::vector<std::int16_t> samples;                ///< the signal from simulated t = 0
    int sampleRateHz = 0;
    std::string description;  ///< e.g. "timeline rendered synthetic, paper detector"
    bool usesDetector = false;
    std::uint32_t detectorFaults = 0;
};

/// Builds the risk for `ticks + 1` ticks of `periodUs`. audioOverride (if not empty) replaces
/// the scenario's audio with a file played from offset 0. False with a one-line error.
[[nodiscard]] bool buildRiskTimeline(const Scenario& scenario, DetectorKind detector, int ticks, std::uint32_t periodUs,
                                     const std::string& audioOverride, RiskTimeline& out, std::string& error);

/// For each tick k in [0, ticks]: the index of the last of hopCount hops ending at or before
/// k*periodUs (-1: none yet).
[[nodiscard]] std::vector<int> lastHopPerTick(int hopCount, int hopSamples, int sampleRateHz, int ticks,
                                              std::uint32_t periodUs);

}  // namespace sim
