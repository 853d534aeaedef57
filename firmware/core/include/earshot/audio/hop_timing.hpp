// SPDX-License-Identifier: MIT
#pragma once
// The detectors' time base.

namespace earshot::audio {

/// Time base derived from a config: hop and frame lengths in samples, durations in hops.
struct HopTiming {
    int sampleRateHz = 16000;  ///< clamped to [kMinSampleRateHz, kMaxSampleRateHz]
    int hopSamples = 64;       ///< samples per hop, 1..kMaxHopSamples
    int frameHops = 4;         ///< hops per frame, 1..kMaxFrameHops
    bool valid = true;         ///< false when make() had to clamp a value
    /// Hops closest to a duration (at least minHops).
    [[nodiscard]] int hops(float ms, int minHops = 1) const;
    static HopTiming make(int sampleRateHz, float hopMs, float frameMs);
};

}  // namespace earshot::audio
