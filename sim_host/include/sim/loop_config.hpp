// SPDX-License-Identifier: MIT
#pragma once
// The one mapping from a scenario and a controller to the firmware loop's configuration, shared
// by the simulator, the sweep and the benchmarks, so they all run the same controller.
#include <vector>

#include "earshot/app/loop_config.hpp"
#include "earshot/safety/robust_margin.hpp"
#include "earshot/timing/control_period.hpp"
#include "sim/controllers.hpp"
#include "sim/scenario.hpp"

namespace sim {

/// The scenario's control period (dt rounded to whole microseconds).
[[nodiscard]] earshot::ControlPeriod controlPeriod(const Scenario& scenario);

/// The filter parameters of the scenario's [controller] table (gains, limits, ellipse aspect).
[[nodiscard]] earshot::safety::FilterParams filterParams(const Scenario& scenario, earshot::safety::BarrierMode mode);

/// LoopConfig for one trial: the scenario's waypoints and timing, these obstacles (perturbed or
/// not), and the controller's options (the beyond-paper ones add walls, the governor, the
/// resolver and the relaxation chain). Obstacles beyond app::kMaxWorldObstacles and walls
/// beyond safety::kMaxWalls are left out (the scenario parser rejects such files).
/// With [imperfections] the odometry checks allow their latency and noise, and the "-plus"
/// controllers (with [robust] enabled, on an imperfect robot or the MuJoCo plant) add the
/// latency-compensating estimate and grow the robot by the robust margin. `trial`: the trial's
/// drawn imperfections, which the robot is configured with (its calibrated lag, its sensors'
/// noise); null: the ranges' upper ends.
[[nodiscard]] earshot::app::LoopConfig loopConfig(const Scenario& scenario, const std::vector<ObstacleSpec>& obstacles,
                                                  const ControllerSpec& controller,
                                                  const TrialImperfections* trial = nullptr);

/// The bounds the robust margin is computed from: [robust]'s, or where it gives none, from the
/// trial's imperfections (null: the ranges' upper ends): 3 standard deviations of the
/// estimate's noise (3.5 for the 2-D position), the drive lag.
[[nodiscard]] earshot::safety::UncertaintyBounds uncertaintyBounds(const Scenario& scenario,
                                                                   const TrialImperfections* trial);

/// The robust margin of this controller on this scenario (zero when it does not apply).
[[nodiscard]] earshot::safety::RobustMarginTerms robustMarginOf(const Scenario& scenario,
                                                                const ControllerSpec& controller,
                                                                const TrialImperfections* trial);

/// Whether the robust margin and estimate apply to this controller on this scenario.
[[nodiscard]] bool robustApplies(const Scenario& scenario, const ControllerSpec& controller);

}  // namespace sim
