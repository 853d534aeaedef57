// SPDX-License-Identifier: MIT
#pragma once
// The study `earshot-sim run` makes, as one function for the command line and the Python
// bindings (earshot.sim.run): the settings checked with the same one-line messages, the risk
// timeline built, the Monte Carlo run and the detector named, so both give the same results.
#include <cstdint>
#include <string>

#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"

namespace sim {

/// The run settings as given (before they are checked), with the command line's defaults.
struct RunSettings {
    std::string controllers = "all";
    int trials = 15;
    std::uint64_t seed = 1;
    std::string detector = "robust";
    std::string audioFile;  ///< replaces the scenario's audio (played from t = 0); empty: none
    std::string shard = "1/1";
    int jobs = 0;
};

/// How a message names a setting: as the command line's flag ("--trials") or as a keyword
/// argument ("trials").
enum class SettingNames { Flags, Keywords };

/// Checks `settings` and fills the study options (controllers, trials, seed, shard, jobs) and the
/// detector. False with a one-line error naming the setting. (The audio file is not looked at:
/// the command line checks it after the scenario.)
[[nodiscard]] bool checkRunSettings(const RunSettings& settings, SettingNames names, StudyOptions& options,
                                    DetectorKind& detector, std::string& error);

struct RunOutput {
    RiskTimeline risk;
    StudyResult result;
    double seconds = 0.0;  ///< wall time of the risk timeline and the study
};

/// Builds the risk timeline of `scenario` and runs the study, as `earshot-sim run` does. False
/// with a one-line error.
[[nodiscard]] bool runScenarioStudy(const Scenario& scenario, DetectorKind detector, const std::string& audioFile,
                                    const StudyOptions& options, RunOutput& out, std::string& error);

}  // namespace sim
