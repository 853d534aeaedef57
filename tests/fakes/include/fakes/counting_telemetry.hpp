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
        lastBarrierCount = r.barrierCount;
        lastFirstH1 = r.barrierCount > 0 ? r.barriers[0].h1 : 0.0f;
        lastFilterStatus = r.filterStatus;
        return hal::Status::Ok;
    }
    int records = 0;
    float lastRisk = -1.0f;
    int lastBarrierCount = -1;  ///< obstacle barriers the last record carried
    float lastFirstH1 = 0.0f;   ///< h1 of its first barrier (0 without barriers)
    unsigned lastFilterStatus = 0xff;
};

}  // namespace fakes
