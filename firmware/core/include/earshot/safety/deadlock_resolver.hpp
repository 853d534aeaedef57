// SPDX-License-Identifier: MIT
#pragma once
// Deadlock resolution: the backstepped barrier has an equilibrium in front of an obstacle that
// lies between the robot and its goal (at v = 0 the barrier cannot steer). The resolver detects
// the stall and hands the nominal controller an escape sub-goal beside the obstacle; the safety
// filter is untouched, so the barrier guarantee is kept (docs/safety.md).
#include <cstdint>

#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/world.hpp"
#include "earshot/timing/control_period.hpp"

namespace earshot::safety {

struct DeadlockParams {
    float stallSpeedMps = 0.05f;  ///< slower than this counts as stalled
    float stallTimeS = 1.0f;      ///< stalled this long in front of a barrier: deadlock
    float blockingH1 = 2.0f;      ///< a barrier with h1 below this, ahead, can block
    float clearanceM = 0.25f;     ///< sub-goal distance outside the enforced barrier
    float reachM = 0.2f;          ///< sub-goal reached within this distance
    float timeoutS = 12.0f;       ///< give up an escape after this long (then try the other side)
    float clearViewH1 = 0.3f;     ///< end the escape once the line to the waypoint keeps h1 above this
};

class DeadlockResolver {
public:
    explicit DeadlockResolver(const DeadlockParams& params = DeadlockParams{}, ControlPeriod period = ControlPeriod{})
        : params_(params), dtS_(period.seconds()) {}

    /// The target the nominal controller should steer to this tick: `in.goal` (the waypoint) or
    /// an escape sub-goal. `previous` is the filter's output of the last tick (its barrier
    /// reports say which barrier blocks and how large it is).
    [[nodiscard]] Vec2f update(const World& world, const FilterInputs& in, const FilterOutputs& previous,
                               float waypointReachM);

    [[nodiscard]] bool escaping() const { return escaping_; }
    [[nodiscard]] std::uint32_t escapes() const { return escapes_; }
    void reset();

private:
    DeadlockParams params_;
    float dtS_;
    float stalledS_ = 0.0f;
    float escapeS_ = 0.0f;
    bool escaping_ = false;
    int blocker_ = -1;
    float preferredSide_ = 0.0f;  ///< +1/-1 after a timeout forces the other side
    Vec2f subGoal_ = Vec2f::Zero();
    Vec2f escapeDirection_ = Vec2f::Zero();  ///< unit obstacle -> waypoint at the start
    Vec2f blockerCenter_ = Vec2f::Zero();
    std::uint32_t escapes_ = 0;
};

}  // namespace earshot::safety
