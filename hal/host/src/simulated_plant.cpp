// SPDX-License-Identifier: MIT
#include "hal_host/simulated_plant.hpp"

#include <cmath>

#include "earshot/math/saturate.hpp"

namespace hal::host {

Status SimulatedPlant::read(OdomSample& out) {
    out.state.x = static_cast<float>(state_.x);
    out.state.y = static_cast<float>(state_.y);
    out.state.v = static_cast<float>(state_.v);
    // Report the heading wrapped to [-pi, pi) as an encoder/IMU would; the plant keeps it unwrapped.
    out.state.theta = static_cast<float>(std::remainder(state_.theta, 2.0 * M_PI));
    out.timestampUs = clock_.nowUs();
    out.valid = true;
    return Status::Ok;
}

Status SimulatedPlant::write(const ActuatorCommand& command) {
    if (!std::isfinite(command.accelMps2) || !std::isfinite(command.omegaRadps)) {
        earshot::math::saturatingAdd(faults_.rejectedCommands);
        a_ = 0.0;
        omega_ = 0.0;
        return Status::Invalid;
    }
    a_ = static_cast<double>(command.accelMps2);
    omega_ = static_cast<double>(command.omegaRadps);
    return Status::Ok;
}

}  // namespace hal::host
