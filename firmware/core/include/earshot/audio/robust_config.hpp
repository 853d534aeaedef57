// SPDX-License-Identifier: MIT
#pragma once
// Configuration of the robust detector.

namespace earshot::audio {

/// Configuration of RobustDetector. Cue definitions: docs/audio.md.
struct RobustConfig {
    int sampleRateHz = 16000;
    float frameMs = 8.0f;       ///< envelope frame (2 hops): keeps 33 Hz blows sharp
    float hopMs = 4.0f;         ///< 250 Hz envelope rate (Nyquist 125 Hz: no aliasing of 15-45 Hz)
    float highPassHz = 700.0f;  ///< pre-filter: blows are broadband, engines and rumble are not
    // Level cue: power dB of the high-passed frame over a low-percentile floor.
    float floorWindowS = 6.0f;
    float floorQuantile = 0.2f;
    int floorDecimation = 4;        ///< floor takes every n-th hop's level
    float floorFreezeMaxS = 10.0f;  ///< floor frozen while ON, for at most this long
    float snrLowDb = 0.5f;          ///< level score ramps from 0 at snrLowDb ...
    float snrHighDb = 2.5f;         ///< ... to 1 at snrHighDb (power dB)
    // Periodicity cue: detrended envelope, exponentially weighted autocorrelation, peak prominence.
    float detrendMs = 40.0f;
    float periodTauMs = 200.0f;
    float lagMinMs = 28.0f;  ///< 35.7 Hz
    float lagMaxMs = 72.0f;  ///< 13.9 Hz
    float periodLow = 0.20f;
    float periodHigh = 0.45f;
    // Impulsiveness cue: crest of the 1 ms envelope over a window, smoothed.
    float crestWindowMs = 64.0f;
    float crestTauMs = 60.0f;
    float crestLowDb = 3.9f;
    float crestHighDb = 4.7f;
    // ... and a pulse-shaped envelope period: (rho(T) + rho(T/2)) / 2 is 0 for a sinusoidal
    // (engine) modulation and positive for a train of short blows.
    float shapeLow = 0.01f;
    float shapeHigh = 0.05f;
    float shapeTauMs = 100.0f;  ///< one-pole smoothing of the shape (the chosen peak can jump)
    // Decision on the combined score (min of the three cue scores).
    float scoreOn = 0.5f;
    float scoreOff = 0.2f;
    float onDelayMs = 60.0f;
    float offDelayMs = 200.0f;
    float silenceDbfs = -90.0f;  ///< below this frame level the input is digital silence (score 0)
    float faultTimeoutMs = 100.0f;
    float faultRecoverMs = 500.0f;
};

}  // namespace earshot::audio
