// SPDX-License-Identifier: MIT
#pragma once
// Rates, capacities and sample limits of the jackhammer detectors (docs/audio.md). Every buffer
// is sized at compile time for 48 kHz and the largest window.

namespace earshot::audio {

inline constexpr int kMinSampleRateHz = 8000;
inline constexpr int kMaxSampleRateHz = 48000;
inline constexpr int kMaxHopSamples = 480;  ///< 10 ms at 48 kHz
inline constexpr int kMaxFrameHops = 16;    ///< a frame is 1..16 hops long
inline constexpr int kMaxFloorValues = 2048;
inline constexpr int kMaxPeriodFrames = 512;
inline constexpr int kMaxLagHops = 64;
inline constexpr float kInt16Scale = 1.0f / 32768.0f;
/// Samples beyond +-64 full scale are not audio (and their squares could overflow the sums):
/// they are treated like NaN (a fault hop).
inline constexpr float kMaxAbsSample = 64.0f;

}  // namespace earshot::audio
