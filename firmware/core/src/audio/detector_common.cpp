// SPDX-License-Identifier: MIT
// What the detectors share: time base, per-hop framing and fail-safe, filter design.
#include <cmath>

#include "earshot/audio/detector.hpp"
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

HopFramer::HopStatus HopFramer::endHop(float hopEnergy) {
    samples_ += static_cast<std::uint64_t>(hopFill_);
    hopFill_ = 0;
    HopStatus status{hopInvalid_, false, 0.0f};
    hopInvalid_ = false;
    failSafe_.step(status.fault);
    if (status.fault) {
        hopsSinceInvalid_ = 0;  // the next frameHops frames would contain the bad hop
    } else {
        hopEnergy_[static_cast<std::size_t>(hopEnergyHead_)] = hopEnergy;
        hopEnergyHead_ = hopEnergyHead_ + 1 == timing_.frameHops ? 0 : hopEnergyHead_ + 1;
        if (hopsSinceInvalid_ < timing_.frameHops) {
            ++hopsSinceInvalid_;
        }
    }
    if (!status.fault && hopsSinceInvalid_ >= timing_.frameHops) {
        float frameEnergy = 0.0f;
        for (int i = 0; i < timing_.frameHops; ++i) {
            frameEnergy += hopEnergy_[static_cast<std::size_t>(i)];
        }
        status.frameReady = true;
        status.framePower = frameEnergy / static_cast<float>(timing_.hopSamples * timing_.frameHops);
    }
    return status;
}

HopReport HopFramer::report(bool fault) {
    const bool failSafeOn = failSafe_.active();
    state_ = failSafeOn ? 1 : gate_.state();
    HopReport r = last_;
    r.endSample = samples_;
    r.state = state_;
    r.fault = failSafeOn ? 2 : (fault ? 1 : 0);
    return r;
}

void HopFramer::resetFraming() {
    hopFill_ = 0;
    hopInvalid_ = false;
    samples_ = 0;
    hopEnergy_.fill(0.0f);
    hopEnergyHead_ = 0;
    hopsSinceInvalid_ = 0;
    gate_.reset();
    failSafe_.reset();
    state_ = 0;
    last_ = HopReport{};
}

Biquad Biquad::highPass(float cutoffHz, float sampleRateHz) {
    Biquad q;
    const float nyquist = 0.5f * sampleRateHz;
    if (!(cutoffHz > 0.0f) || !(cutoffHz < 0.9f * nyquist)) {
        return q;  // pass-through
    }
    const float w0 = math::kTwoPi * cutoffHz / sampleRateHz;
    const float cw = std::cos(w0);
    const float alpha = std::sin(w0) / (2.0f * 0.70710678f);
    const float a0 = 1.0f + alpha;
    q.b0 = (1.0f + cw) / (2.0f * a0);
    q.b1 = -(1.0f + cw) / a0;
    q.b2 = q.b0;
    q.a1 = -2.0f * cw / a0;
    q.a2 = (1.0f - alpha) / a0;
    return q;
}

}  // namespace earshot::audio
