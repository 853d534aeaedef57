// SPDX-License-Identifier: MIT
#pragma once
// Telemetry port: one record per control tick. Implementations may drop records (counted by the
// caller through the returned status) but must never block the loop.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

struct TelemetryRecord {
    std::uint64_t timeUs = 0;
    std::uint32_t tick = 0;
    earshot::UnicycleState state{};
    float risk = 0.0f;                           ///< audio risk z used this tick
    int waypointIndex = 0;
    const earshot::safety::FilterOutputs* filter = nullptr;  ///< valid during the call only
};

class Telemetry : public Port {
public:
    [[nodiscard]] virtual Status publish(const TelemetryRecord& record) = 0;

protected:
    Telemetry() = default;
    ~Telemetry() = default;
};

}  // namespace hal
