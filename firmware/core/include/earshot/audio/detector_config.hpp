// SPDX-License-Identifier: MIT
#pragma once
// Configuration of the paper's detector.

namespace earshot::audio {

/// Configuration of PaperDetector (and the time base shared by all detectors). Out-of-range
/// values are clamped to the nearest supported value and valid() reports false.
struct DetectorConfig {
    int sampleRateHz = 16000;    ///< 8000..48000
    float frameMs = 16.0f;       ///< N = 256 samples at 16 kHz; whole number of hops (rounded)
    float hopMs = 4.0f;          ///< 64 samples at 16 kHz (rounded to whole samples)
    float floorWindowS = 3.0f;   ///< M: median over the last M frame RMS values
    float periodWindowS = 1.0f;  ///< K: autocorrelation window of frame RMS values
    float lagMinMs = 28.0f;      ///< lag band of f_peak = max rho(tau): 10-35.7 Hz
    float lagMaxMs = 100.0f;
    float snrOnDb = 2.0f;     ///< mu_on  (SNR_dB = 10 log10 of an RMS ratio, as printed)
    float snrOffDb = -1.0f;   ///< mu_off
    float periodOn = 0.22f;   ///< gamma_on
    float periodOff = 0.12f;  ///< gamma_off
    float onDelayMs = 180.0f;
    float offDelayMs = 400.0f;
    float faultTimeoutMs = 100.0f;   ///< continuous fault time before the fail-safe forces ON
    float faultRecoverMs = 1000.0f;  ///< fault-free time before the fail-safe lets go
};

}  // namespace earshot::audio
