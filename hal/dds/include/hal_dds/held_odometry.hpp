// SPDX-License-Identifier: MIT
#pragma once
// Odometry that arrives slower than the loop runs: between two samples the loop would see the
// same (older and older) state, and its velocity output v + a dt would restart from the same old
// v every tick, so braking would not add up. A held sample is instead carried forward over each
// period with the command in force during it, as a velocity-controlled drive follows it: v is
// the commanded speed, the pose moves along the commanded arc. The timestamp stays the
// sample's, so its age (and the stale check) is untouched. Pure, no allocation.
#include <cmath>
#include <cstdint>

#include "hal/actuator_sink.hpp"
#include "hal/odometry_source.hpp"

namespace hal::dds {

class HeldOdometry {
public:
    explicit HeldOdometry(float periodS) : periodS_(periodS) {}

    /// The state the loop uses this tick: `sample` itself when it is new, else the held state
    /// carried one period forward under `lastCommand` (what the loop sent last tick).
    [[nodiscard]] OdomSample update(const OdomSample& sample, const ActuatorCommand& lastCommand) {
        if (!haveHeld_ || sample.timestampUs != held_.timestampUs || !sample.valid) {
            held_ = sample;
            haveHeld_ = true;
            return held_;
        }
        earshot::UnicycleState& s = held_.state;
        const float v = lastCommand.velocityMps;
        const float w = lastCommand.omegaRadps;
        const float mid = s.theta + 0.5f * w * periodS_;  // midpoint heading: second order in w dt
        s.x += v * std::cos(mid) * periodS_;
        s.y += v * std::sin(mid) * periodS_;
        s.theta += w * periodS_;
        s.v = v;
        return held_;
    }

private:
    float periodS_;
    OdomSample held_{};
    bool haveHeld_ = false;
};

}  // namespace hal::dds
