// SPDX-License-Identifier: MIT
#pragma once
// Actuator port: the command the drive executes until the next write (zero-order hold).
#include <cstdint>

#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

struct ActuatorCommand {
    float accelMps2 = 0.0f;    ///< forward acceleration a [m/s^2]
    float omegaRadps = 0.0f;   ///< yaw rate omega [rad/s]
    float velocityMps = 0.0f;  ///< v + a dt, for drives that take a first-order speed command
    std::uint64_t timestampUs = 0;
};

class ActuatorSink : public Port {
public:
    /// Hands the command to the drive. Error: the drive did not take it (it keeps its own
    /// fallback, e.g. a watchdog stop).
    [[nodiscard]] virtual Status write(const ActuatorCommand& command) = 0;

protected:
    ActuatorSink() = default;
    ~ActuatorSink() = default;
};

}  // namespace hal
