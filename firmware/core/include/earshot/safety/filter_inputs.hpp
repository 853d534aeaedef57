// SPDX-License-Identifier: MIT
#pragma once
// What the safety filter takes each tick besides the World: the robot's state, its target and
// the audio risk. Small plain data, cheap to copy for look-ahead (InflationGovernor).
#include "earshot/math/types.hpp"

namespace earshot::safety {

struct FilterInputs {
    UnicycleState state{};
    Vec2f goal = Vec2f::Zero();  ///< current target waypoint (aligns the ellipses)
    /// When set, the nominal command steers to steerTarget instead of goal (an escape sub-goal
    /// from DeadlockResolver); the barriers stay aligned to the waypoint, so they do not turn.
    bool steerOverride = false;
    Vec2f steerTarget = Vec2f::Zero();
    /// The nominal target (steerTarget when steerOverride is set) is the final goal: the
    /// scheduled nominal law arrives there to a stop.
    bool stopAtGoal = false;
    /// When set, the nominal command is `nominal` (clamped to the input box) instead of the
    /// nominal law's: an external planner's command (app::ExternalNominal). The goal then only
    /// aligns the ellipses.
    bool externalNominal = false;
    Vec2f nominal = Vec2f::Zero();
    float risk = 0.0f;  ///< audio risk z in [0, 1]: inflation d = dBase * z for every obstacle
    /// dz/dt [1/s] over the coming tick (a rate-limited inflation, InflationGovernor). Non-zero
    /// adds the barrier's time derivative to the constraint, so inflating stays a CBF.
    float riskRate = 0.0f;
};

}  // namespace earshot::safety
