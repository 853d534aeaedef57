// SPDX-License-Identifier: MIT
#pragma once
// Odometry from a double-precision reference plant, with a fault injected on demand.
#include <cmath>

#include "fakes/fake_clock.hpp"
#include "hal/odometry_source.hpp"
#include "unicycle_reference.hpp"

namespace fakes {

class ScriptedOdometry final : public hal::OdometrySource {
public:
    explicit ScriptedOdometry(const FakeClock& clock) : clock_(clock) {}
    [[nodiscard]] hal::Status read(hal::OdomSample& out) override {
        if (status != hal::Status::Ok && status != hal::Status::Invalid) {
            return status;
        }
        if (!freeze) {
            sample.state = earshot::UnicycleState{static_cast<float>(s.x) + dx, static_cast<float>(s.y),
                                                  static_cast<float>(s.v) + dv, static_cast<float>(s.th) + dth};
            sample.timestampUs = clock_.nowUs();
            sample.valid = true;
        }
        if (poison) {
            sample.state.y = poisonValue;
        }
        out = sample;
        return status;
    }
    reference::State s{};
    hal::Status status = hal::Status::Ok;
    bool freeze = false;  ///< keep returning the last sample (timestamp does not advance)
    bool poison = false;
    float poisonValue = NAN;
    float dx = 0.0f, dv = 0.0f, dth = 0.0f;  ///< offsets added to the true state (jumps)
    hal::OdomSample sample{};

private:
    const FakeClock& clock_;
};

}  // namespace fakes
