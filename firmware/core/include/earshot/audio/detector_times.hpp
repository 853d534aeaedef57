// SPDX-License-Identifier: MIT
#pragma once
// The times every detector config has, in one place so that one validation serves all three.

namespace earshot::audio {

/// Floor window, gate delays and fail-safe times of a detector config (DetectorConfig,
/// RobustConfig, EnergyConfig). HopFramer::configureTimes validates them.
struct DetectorTimes {
    float floorWindowS;
    float onDelayMs;
    float offDelayMs;
    float faultTimeoutMs;
    float faultRecoverMs;

    template <class Config>
    [[nodiscard]] static DetectorTimes of(const Config& config) {
        return {config.floorWindowS, config.onDelayMs, config.offDelayMs, config.faultTimeoutMs, config.faultRecoverMs};
    }
};

}  // namespace earshot::audio
