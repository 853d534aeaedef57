// SPDX-License-Identifier: MIT
#pragma once
// Monte Carlo over trials and controllers. Trial t uses obstacles perturbed with
// trialSeed(seed, t) for every controller (paired comparison). Trials are spread over worker
// threads; each result lands in its own slot and summaries are taken in trial order, so a
// parallel run, a serial run and any split into shards give identical numbers.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/trial.hpp"

namespace hal {
class Telemetry;
}

namespace sim {

struct StudyOptions {
    int trials = 15;
    std::uint64_t seed = 1;
    int shardIndex = 1;  ///< 1-based: this shard runs trials t with t % shardCount == shardIndex - 1
    int shardCount = 1;
    int jobs = 0;                  ///< worker threads (0: hardware concurrency)
    std::vector<int> controllers;  ///< indices into kControllers
    std::string traceDir;          ///< non-empty: per-trial CSV traces there
    /// Without traceDir: the telemetry trial `trial` of controller `controller` (an index into
    /// kControllers) publishes to, or null for none. Called from the worker threads, once per
    /// trial and controller (the Python bindings keep traces in memory this way).
    std::function<hal::Telemetry*(int trial, int controller)> telemetryFor;
};

struct ControllerResults {
    int controller = 0;                ///< index into kControllers
    std::vector<TrialMetrics> trials;  ///< ascending trial index
};

struct StudyResult {
    std::string scenario;  ///< scenario name
    std::string audio;     ///< how the risk was made
    std::string detector;  ///< "paper", "robust" or "none"
    bool hasAudio = false;
    int trials = 0;  ///< trials in the whole study (all shards)
    std::uint64_t seed = 0;
    int shardIndex = 1;
    int shardCount = 1;
    std::vector<ControllerResults> controllers;
};

/// False with a one-line error (only trace-file failures can fail).
[[nodiscard]] bool runStudy(const Scenario& scenario, const RiskTimeline& risk, const StudyOptions& options,
                            StudyResult& out, std::string& error);

}  // namespace sim
