// SPDX-License-Identifier: MIT
#pragma once
// Telemetry fake: counts the records and keeps what the tests look at from the last one.
#include "hal/telemetry.hpp"

namespace fakes {

class CountingTelemetry final : public hal::Telemetry {
public:
    [[nodiscard]] hal::Status publish(const hal::TelemetryRecord& r) override {
        ++records;
        lastRisk = r.risk;
        hadFilter = r.filter != nullptr;
        return hal::Status::Ok;
    }
    int records = 0;
    float lastRisk = -1.0f;
    bool hadFilter = false;
};

}  // namespace fakes
