// SPDX-License-Identifier: MIT
#pragma once
// Odometry fake: returns the sample and the status the test sets (the sample only with Ok or
// Invalid, as a real source fills it only then).
#include "hal/odometry_source.hpp"

namespace fakes {

class FakeOdometry final : public hal::OdometrySource {
public:
    [[nodiscard]] hal::Status read(hal::OdomSample& out) override {
        if (status == hal::Status::Ok || status == hal::Status::Invalid) {
            out = sample;
        }
        return status;
    }
    hal::Status status = hal::Status::Ok;
    hal::OdomSample sample{};
};

}  // namespace fakes
