// SPDX-License-Identifier: MIT
#pragma once
// Configuration of the bearing (direction of arrival) estimator.
#include <array>

namespace earshot::audio {

inline constexpr int kMaxMics = 4;
inline constexpr int kMaxMicPairs = kMaxMics * (kMaxMics - 1) / 2;

/// A microphone's position in the robot frame [m] (x forward, y left).
struct MicPosition {
    float xM = 0.0f;
    float yM = 0.0f;
};

/// Configuration of BearingEstimator. Channel i of the interleaved input is mics[i].
struct BearingConfig {
    int sampleRateHz = 16000;
    int micCount = 4;  ///< 2..the estimator's MaxMics (kMaxMics); the input must have exactly this many channels
    /// Default: a 10 cm square centred on the robot origin.
    std::array<MicPosition, kMaxMics> mics{{{0.05f, 0.05f}, {-0.05f, 0.05f}, {-0.05f, -0.05f}, {0.05f, -0.05f}}};
    float speedOfSoundMps = 343.0f;  ///< 250..450
    int frameSamples = 512;          ///< analysis frame (Hann window), a power of two 64..1024
    /// A power of two frameSamples..1024. Equal to the frame: the correlation is circular, but
    /// the Hann window's tails make the wrapped part negligible at the few lags searched (the
    /// bearing tests measure the same errors as with 2 x frameSamples, which removes the wrap
    /// entirely and costs 1.8 times as much).
    int fftSize = 512;
    /// One frame is analysed (and one estimate made) per interval: 128 ms = 2048 samples at
    /// 16 kHz, 7.8 estimates per second; the cost is about proportional to the rate. At least
    /// one frame long.
    float updateIntervalMs = 128.0f;
    float averagingMs = 500.0f;  ///< time constant of the cross-spectrum average
    /// Band of the GCC: jackhammer blows are broadband; below 500 Hz lie engines and rumble. The
    /// upper edge is capped at 0.8 Nyquist, where the interpolation kernel stays accurate.
    float bandLowHz = 500.0f;
    float bandHighHz = 6000.0f;
    /// Confidence ramps from 0 to 1 as the steered peak rises from psrLow to psrHigh times the
    /// correlations' sidelobe RMS (incoherent noise peaks at about 2-3).
    float psrLow = 4.0f;
    float psrHigh = 8.0f;
};

}  // namespace earshot::audio
