// SPDX-License-Identifier: MIT
#pragma once
// hal::Telemetry over the semihosting console: one formatted line per control tick.
#include "board/console.hpp"
#include "earshot/testbed/pil_trial.hpp"
#include "hal/telemetry.hpp"

namespace earshot::mps2 {

class SemihostTelemetry final : public hal::Telemetry {
public:
    SemihostTelemetry() = default;
    ~SemihostTelemetry() = default;
    hal::Status publish(const hal::TelemetryRecord& record) override {
        Line line;
        testbed::formatTelemetry(record, line);
        line.flush();
        return hal::Status::Ok;
    }
};

}  // namespace earshot::mps2
