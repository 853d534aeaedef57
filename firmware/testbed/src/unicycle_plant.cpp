// SPDX-License-Identifier: MIT
#include "earshot/testbed/unicycle_plant.hpp"

#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::testbed {

hal::Status UnicyclePlant::read(hal::OdomSample& out) {
    out.state = state_;
    out.timestampUs = stampUs_;
    out.valid = math::isFinite(state_);
    return out.valid ? hal::Status::Ok : hal::Status::Invalid;
}

hal::Status UnicyclePlant::write(const hal::ActuatorCommand& command) {
    command_ = command;
    math::saturatingAdd(commands_);
    return hal::Status::Ok;
}

void UnicyclePlant::advance(std::uint64_t nowUs) {
    const math::SinCos heading = math::sinCos(state_.theta);
    const float v = state_.v;
    state_.x += v * heading.cos * dtS_;
    state_.y += v * heading.sin * dtS_;
    state_.theta = math::wrapAngle(state_.theta + command_.omegaRadps * dtS_);
    state_.v = v + command_.accelMps2 * dtS_;
    stampUs_ = nowUs;
}

}  // namespace earshot::testbed
