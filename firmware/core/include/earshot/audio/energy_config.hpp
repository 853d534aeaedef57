// SPDX-License-Identifier: MIT
#pragma once
// Configuration of the energy-threshold baseline detector.

namespace earshot::audio {

/// Baseline: power-dB level over a 3 s median floor, ON >= onDb, OFF < offDb, with delays.
struct EnergyConfig {
    int sampleRateHz = 16000;
    float frameMs = 16.0f;
    float hopMs = 4.0f;
    float floorWindowS = 3.0f;
    float onDb = 3.0f;
    float offDb = 1.5f;
    float onDelayMs = 100.0f;
    float offDelayMs = 300.0f;
    float faultTimeoutMs = 100.0f;
    float faultRecoverMs = 500.0f;
};

}  // namespace earshot::audio
