// SPDX-License-Identifier: MIT
#pragma once
// Safety at scale: closed-loop trials over random obstacle fields (docs/reliability.md). Each
// trial draws a walled rectangular room, 1..maxObstacles static circular obstacles, a start and
// a goal, and an audio-risk on/off schedule, all from trialSeed(seed, t); then every selected
// controller drives the firmware ControlLoop through sim::runTrial on the same field (paired).
// Results are summed in trial order, so any thread count gives the same figures.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/trial.hpp"

namespace sweep {

struct FieldOptions {
    int minObstacles = 1;
    int maxObstacles = 16;
    double roomMinM = 5.0;  ///< room side lengths drawn from [roomMinM, roomMaxM]
    double roomMaxM = 12.0;
    double radiusMinM = 0.15;
    double radiusMaxM = 0.5;
    double dBaseMaxM = 0.3;       ///< margin at full risk drawn from [0, dBaseMaxM]
    double meanRiskPhaseS = 4.0;  ///< mean length of the random risk ON / OFF phases
    enum class Risk { Switching, Off, On } risk = Risk::Switching;
};

/// One random field as an in-memory scenario (audio none: the risk comes as z per tick).
struct Field {
    sim::Scenario scenario;
    std::vector<float> zAtTick;
};

/// Deterministic in (options, seed). Start and goal are clear of every inflated obstacle and of
/// the walls; the goal is at least 2 m from the start.
[[nodiscard]] Field makeField(const FieldOptions& options, std::uint64_t seed);

struct ControllerTotals {
    int controller = 0;  ///< index into sim::kControllers
    long trials = 0;
    long successes = 0;
    long deadlocks = 0;
    long violatingTrials = 0;     ///< trials with time inside a physical radius > 0
    double violationTimeS = 0.0;  ///< summed over trials
    double minSignedDistanceM = 1e300;
    std::uint64_t worstSeed = 0;  ///< the trial seed of that minimum (to replay it)
    long inflatedViolatingTrials = 0;
    long wallContactTrials = 0;
    long infeasibleSteps = 0;
    long invalidInputSteps = 0;
    double timeS = 0.0;  ///< summed completion times
};

struct SweepOptions {
    long trials = 1000;
    std::uint64_t seed = 1;
    int jobs = 0;                  ///< 0: hardware concurrency
    std::vector<int> controllers;  ///< indices into sim::kControllers
    FieldOptions field;
    std::vector<std::uint64_t> replaySeeds;  ///< non-empty: run exactly these trial seeds
};

[[nodiscard]] std::vector<ControllerTotals> runSweep(const SweepOptions& options);

/// The totals as JSON (what --json writes); the two double fields keep the nine significant
/// digits they are documented with.
[[nodiscard]] std::string totalsJson(const SweepOptions& options, const std::vector<ControllerTotals>& totals);

/// `earshot-sweep` command line; returns the exit code (1: a barrier controller entered a
/// physical radius, 2: bad usage or output file). `earshot-sweep sites ...` runs sitesMain
/// (sites.hpp).
int sweepMain(int argc, char** argv);

}  // namespace sweep
