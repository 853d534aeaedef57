// SPDX-License-Identifier: MIT
// The detectors' time base: hop and frame lengths from a config, durations in hops.
#include "earshot/audio/hop_timing.hpp"

#include <cmath>

#include "earshot/audio/limits.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
// Nearest integer of a non-negative value, saturated at 1e6 (callers clamp further).
[[nodiscard]] int roundPositive(float x) {
    if (!(x > 0.0f)) {
        return 0;
    }
    return x > 1.0e6f ? 1000000 : static_cast<int>(std::lround(x));
}
}  // namespace

int HopTiming::hops(float ms, int minHops) const {
    if (!math::isFinite(ms) || ms <= 0.0f) {
        return minHops;
    }
    const float hopMs = 1000.0f * static_cast<float>(hopSamples) / static_cast<float>(sampleRateHz);
    const float n = ms / hopMs;
    const int h = roundPositive(n);
    return h < minHops ? minHops : h;
}

HopTiming HopTiming::make(int sampleRateHz, float hopMs, float frameMs) {
    HopTiming t;
    t.valid = true;
    t.sampleRateHz = sampleRateHz;
    if (sampleRateHz < kMinSampleRateHz || sampleRateHz > kMaxSampleRateHz) {
        t.sampleRateHz = sampleRateHz < kMinSampleRateHz ? kMinSampleRateHz : kMaxSampleRateHz;
        t.valid = false;
    }
    const float rate = static_cast<float>(t.sampleRateHz);
    float hop = math::isFinite(hopMs) ? hopMs * rate / 1000.0f : 0.0f;
    int hopSamples = roundPositive(hop);
    if (hopSamples < 1 || hopSamples > kMaxHopSamples) {
        hopSamples = hopSamples < 1 ? 1 : kMaxHopSamples;
        t.valid = false;
    }
    t.hopSamples = hopSamples;
    const float actualHopMs = 1000.0f * static_cast<float>(hopSamples) / rate;
    int frameHops = math::isFinite(frameMs) ? roundPositive(frameMs / actualHopMs) : 0;
    if (frameHops < 1 || frameHops > kMaxFrameHops) {
        frameHops = frameHops < 1 ? 1 : kMaxFrameHops;
        t.valid = false;
    }
    t.frameHops = frameHops;
    return t;
}

}  // namespace earshot::audio
