// SPDX-License-Identifier: MIT
#pragma once
// One closed-loop trial: the firmware control loop (earshot::app::ControlLoop) driving the
// simulated plant through the HAL ports, with metrics sampled on the exact trajectory between
// ticks (metrics.substeps samples per control period).
#include <cstdint>
#include <string>
#include <vector>

#include "earshot/safety/filter_params.hpp"
#include "sim/scenario.hpp"

namespace hal {
class Telemetry;
}

namespace sim {

struct TrialMetrics {
    int trial = 0;
    std::uint64_t seed = 0;
    bool success = false;             ///< every waypoint reached within the time limit
    bool deadlock = false;            ///< |v| < deadlock speed for deadlock time while not done
    double completionTimeS = 0.0;     ///< tick at which the loop reported all waypoints reached (else time limit)
    double pathLengthM = 0.0;         ///< integral of |v| dt up to completion (or the end)
    double minSignedDistanceM = 0.0;  ///< min over time and obstacles of |p - c| - r (physical radius)
    double violationTimeS = 0.0;      ///< time with |p - c| < r for some obstacle
    double minSignedDistanceInflatedM = 0.0;  ///< the same against r + d_base * z(t)
    double violationTimeInflatedS = 0.0;
    double deadlockStartS = -1.0;     ///< when the first deadlock began (-1: none)
    double finalGoalDistanceM = 0.0;  ///< distance to the last waypoint at the end
    int waypointsReached = 0;
    /// The loop found no route to a waypoint ([route] on_unreachable) and stopped or skipped it.
    bool unreachable = false;
    double unreachableAtS = -1.0;  ///< when the first waypoint was declared unreachable (-1: never)
    int waypointsSkipped = 0;      ///< waypoints given up as unreachable (on_unreachable = "skip")
    std::uint32_t qpInfeasibleSteps = 0;
    std::uint32_t invalidInputSteps = 0;
    std::uint32_t wallContacts = 0;  ///< times the robot came into contact with a wall
    /// [plant] model = "mujoco": physical contacts MuJoCo reported between the robot and an
    /// obstacle or wall (new contacts), the deepest penetration and the time in contact.
    std::uint32_t contacts = 0;
    double contactDepthMaxM = 0.0;
    double contactTimeS = 0.0;
    double robustMarginM = 0.0;           ///< the margin the robot was grown by (docs/math.md, "Robust margin")
    std::uint32_t odometryLostTicks = 0;  ///< ticks braked for unusable odometry (drop-outs included)
    std::uint32_t ticks = 0;
    std::uint32_t audioFaultTicks = 0;  ///< ticks the loop enforced z = 1 for a faulted audio path
    /// [nominal] source = "external": ticks braked for a missing or stale planner command.
    std::uint32_t commandLostTicks = 0;
    // Host timing of ControlLoop::tick (not deterministic: never written to JSON).
    std::uint32_t execMaxUs = 0;
    double execMeanUs = 0.0;
};

/// Obstacles of a trial: centres shifted by U(-f r, f r) on each axis, drawn from `seed`.
[[nodiscard]] std::vector<ObstacleSpec> perturbObstacles(const Scenario& scenario, std::uint64_t seed);

struct ControllerSpec;

/// Runs one trial. z[k] is the risk at tick k (size > ticks); audioFaulted[k] != 0 says the
/// audio path is faulted at tick k (RiskTimeline::faultedAtTick; empty: never), which the loop
/// enforces as z = 1. telemetry may be null. `seed` draws the trial's [imperfections].
[[nodiscard]] TrialMetrics runTrial(const Scenario& scenario, const std::vector<ObstacleSpec>& obstacles,
                                    const ControllerSpec& controller, const std::vector<float>& z,
                                    const std::vector<std::uint8_t>& audioFaulted, hal::Telemetry* telemetry,
                                    std::uint64_t seed = 0);

/// The paper's controller with this barrier mode (no beyond-paper options).
[[nodiscard]] TrialMetrics runTrial(const Scenario& scenario, const std::vector<ObstacleSpec>& obstacles,
                                    earshot::safety::BarrierMode mode, const std::vector<float>& z,
                                    hal::Telemetry* telemetry);

/// Number of control ticks in the time limit.
[[nodiscard]] int tickBudget(const Scenario& scenario);
[[nodiscard]] std::uint32_t periodUs(const Scenario& scenario);

}  // namespace sim
