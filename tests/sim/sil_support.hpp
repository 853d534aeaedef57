// SPDX-License-Identifier: MIT
#pragma once
// Runs studies in-process for the SIL tests.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/summary.hpp"
#include "sim/trial.hpp"

namespace siltest {

inline std::string scenarioPath(const char* name) { return std::string(EARSHOT_SCENARIO_DIR) + "/" + name; }

inline sim::Scenario load(const char* name) {
    sim::Scenario s;
    std::string error;
    const bool ok = sim::loadScenario(scenarioPath(name), s, error);
    INFO(error);
    REQUIRE(ok);
    return s;
}

inline sim::StudyResult study(const sim::Scenario& s, int trials, std::uint64_t seed, int jobs = 0,
                              sim::DetectorKind detector = sim::DetectorKind::Paper, int shardIndex = 1,
                              int shardCount = 1, std::vector<int> controllers = {0, 1, 2}) {
    sim::RiskTimeline risk;
    std::string error;
    REQUIRE(sim::buildRiskTimeline(s, detector, sim::tickBudget(s), sim::periodUs(s), "", risk, error));
    sim::StudyOptions o;
    o.trials = trials;
    o.seed = seed;
    o.jobs = jobs;
    o.controllers = controllers;
    o.shardIndex = shardIndex;
    o.shardCount = shardCount;
    sim::StudyResult r;
    REQUIRE(sim::runStudy(s, risk, o, r, error));
    r.detector = risk.usesDetector ? sim::detectorName(detector) : "none";
    return r;
}

}  // namespace siltest
