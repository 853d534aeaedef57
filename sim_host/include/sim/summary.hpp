// SPDX-License-Identifier: MIT
#pragma once
// Summaries of a study: the paper's table (Markdown), the JSON summary, and reading it back.
#include <string>
#include <vector>

#include "sim/monte_carlo.hpp"

namespace sim {

/// Mean and population standard deviation (divide by n, as numpy's default) of n values.
struct Stat {
    int n = 0;
    double mean = 0.0;
    double std = 0.0;
    double min = 0.0;
    double max = 0.0;
};

[[nodiscard]] Stat statOf(const std::vector<double>& values);

struct ControllerSummary {
    int trials = 0;
    int success = 0;
    Stat pathLength, minDistance, violationTime, completionTime;  // over successful trials
    Stat minDistanceAll, violationTimeAll;                        // physical radius, all trials
    Stat minDistanceInflatedAll, violationTimeInflatedAll;        // inflated margin, all trials
    Stat minDistanceInflated;                                     // inflated margin, successful
    int deadlocks = 0;                                            ///< trials with at least one deadlock
    int deadlocksRecovered = 0;                                   ///< of those, trials that still reached the goal
    long long qpInfeasibleSteps = 0;                              ///< summed over trials
    long long invalidInputSteps = 0;
    long long wallContacts = 0;
    long long contacts = 0;  ///< physical contacts (MuJoCo plant), summed over trials
    int trialsWithContact = 0;
    double contactDepthMaxM = 0.0;
    int trialsWithViolation = 0;  ///< trials with any physical-radius violation
    int unreachable = 0;          ///< trials where a waypoint was found to have no route
};

[[nodiscard]] ControllerSummary summarise(const std::vector<TrialMetrics>& trials);

/// The paper's table layout plus a second table with the extra metrics.
[[nodiscard]] std::string markdownTables(const StudyResult& result);

/// The JSON summary (fields listed in docs/sim.md), with per-trial records for merge.
[[nodiscard]] std::string toJson(const StudyResult& result);

/// Reads a summary written by toJson. False with "what" in error.
[[nodiscard]] bool fromJson(const std::string& text, StudyResult& out, std::string& error);

}  // namespace sim
