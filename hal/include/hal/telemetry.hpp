// SPDX-License-Identifier: MIT
#pragma once
// Telemetry port: one record per control tick. Implementations may drop records (counted by the
// caller through the returned status) but must never block the loop. The record is plain data
// (a copy of what the tick decided), so the port does not depend on the safety core.
#include <array>
#include <cstdint>

#include "earshot/math/types.hpp"
#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

/// Barrier reports a record holds at most (the app asserts that it covers the filter's).
inline constexpr int kMaxTelemetryBarriers = 16;

/// One obstacle barrier's CBF terms this tick: h1, h2 and the constraint row lgH2 . u >= rhs.
struct BarrierTelemetry {
    float h1;
    float h2;
    earshot::Vec2f lgH2;
    float rhs;
};

struct TelemetryRecord {
    std::uint64_t timeUs = 0;
    std::uint32_t tick = 0;
    earshot::UnicycleState state{};
    float risk = 0.0f;  ///< audio risk z used this tick
    int waypointIndex = 0;
    std::uint8_t routeStatus = 0;               ///< app::RouteStatus: 0 direct, 1 planning, 2 following, 3 unreachable
    earshot::Vec2f u = earshot::Vec2f::Zero();  ///< command [a, omega]
    earshot::Vec2f uNom = earshot::Vec2f::Zero();                  ///< nominal command before the filter
    std::uint8_t filterStatus = 0;                                 ///< the filter's status code (0: ok)
    int barrierCount = 0;                                          ///< valid entries of `barriers`
    std::array<BarrierTelemetry, kMaxTelemetryBarriers> barriers;  ///< [barrierCount..) unspecified
};

class Telemetry : public Port {
public:
    [[nodiscard]] virtual Status publish(const TelemetryRecord& record) = 0;

protected:
    Telemetry() = default;
    ~Telemetry() = default;
};

}  // namespace hal
