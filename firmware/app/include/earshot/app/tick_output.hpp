// SPDX-License-Identifier: MIT
#pragma once
// The last stage of a tick: what goes to the drive and what goes to telemetry, both plain data
// built from the filter's outputs.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "hal/actuator_sink.hpp"
#include "hal/telemetry.hpp"

namespace earshot::app {

static_assert(hal::kMaxTelemetryBarriers >= safety::kMaxObstacles, "a telemetry record holds every obstacle barrier");

/// The drive command of this tick's outputs, stamped with the tick's start time.
[[nodiscard]] hal::ActuatorCommand actuatorCommand(const safety::FilterOutputs& outputs, std::uint64_t timeUs);

/// Fills `record` (time, tick, state, risk and waypoint already set by the caller) with the
/// command, the status and the obstacle barriers' CBF terms of `outputs`.
void describeOutputs(const safety::FilterOutputs& outputs, hal::TelemetryRecord& record);

}  // namespace earshot::app
