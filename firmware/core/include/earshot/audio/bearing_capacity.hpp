// SPDX-License-Identifier: MIT
#pragma once
// Compile-time capacities of the bearing estimator: the GCC band a config gives, and the
// capacities of the compact instance (CompactBearingEstimator) that an MCU image links.
#include "earshot/audio/bearing_config.hpp"

namespace earshot::audio {

namespace detail {

inline constexpr int kMinBandFirstBin = 2;                               // DC and the Hann window's leakage of it
inline constexpr float kMaxBandNyquist = 0.8f;                           // the interpolation kernel's accurate range
constexpr int floorNonNegative(float x) { return static_cast<int>(x); }  // x in [0, 2^24)
constexpr int ceilNonNegative(float x) {
    const int i = static_cast<int>(x);
    return static_cast<float>(i) < x ? i + 1 : i;
}

}  // namespace detail

/// Bins [firstBin, lastBin] of an FFT.
struct BandBins {
    int firstBin = 0;
    int lastBin = 0;
    [[nodiscard]] constexpr int count() const { return lastBin - firstBin + 1; }
};

/// The GCC band the bearing estimator uses for [lowHz, highHz] with an fftSize-point FFT at
/// rateHz, both already validated (0 <= lowHz < highHz, lowHz below Nyquist): bins ceil(lowHz N /
/// fs) to floor(min(highHz, fs / 2) N / fs), from bin 2 and at most 0.8 Nyquist. The estimator
/// replaces a band of fewer than 4 bins by bins 2 to 0.8 Nyquist, and truncates one beyond its
/// band capacity (flagging the config in both cases). Usable in constant expressions, to size an
/// instance for a config.
constexpr BandBins bearingBand(int fftSize, float rateHz, float lowHz, float highHz) {
    const float nyquist = 0.5f * rateHz;
    const float high = highHz > nyquist ? nyquist : highHz;
    const float binsPerHz = static_cast<float>(fftSize) / rateHz;
    const int capBin = static_cast<int>(detail::kMaxBandNyquist * (0.5f * static_cast<float>(fftSize)));
    const int first = detail::ceilNonNegative(lowHz * binsPerHz);
    const int last = detail::floorNonNegative(high * binsPerHz);
    return BandBins{first < detail::kMinBandFirstBin ? detail::kMinBandFirstBin : first, last < capBin ? last : capBin};
}

/// Capacities of CompactBearingEstimator: the default config (bearing_config.hpp) and what it
/// may vary without growing the object. 4 microphones, FFTs up to 512 points, the default band
/// (500-6000 Hz: 177 bins of a 512-point FFT at 16 kHz, any band up to that many bins), and
/// pairs up to 15 samples of travel apart (0.32 m at 16 kHz; the default 10 cm square searches 8 lags).
inline constexpr int kCompactMics = BearingConfig{}.micCount;
inline constexpr int kCompactFftSize = BearingConfig{}.fftSize;
inline constexpr int kCompactBandBins =
    bearingBand(BearingConfig{}.fftSize, static_cast<float>(BearingConfig{}.sampleRateHz), BearingConfig{}.bandLowHz,
                BearingConfig{}.bandHighHz)
        .count();
inline constexpr int kCompactLagSamples = 16;

}  // namespace earshot::audio
