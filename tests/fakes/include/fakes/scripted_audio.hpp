// SPDX-License-Identifier: MIT
#pragma once
// Audio fake: quiet noise, as many samples as the test makes pending, and missing samples
// reported on demand (an overrun).
#include <algorithm>
#include <cstdint>

#include "hal/audio_source.hpp"

namespace fakes {

class ScriptedAudio final : public hal::AudioSource {
public:
    [[nodiscard]] hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override {
        out = hal::AudioRead{};
        if (pendingMissing > 0) {
            out.missingSamples = pendingMissing;
            pendingMissing = 0;
        }
        const int n = std::min(capacity, pending);
        for (int i = 0; i < n; ++i) {
            buffer[i] = static_cast<std::int16_t>((phase_++ * 7919) % 200 - 100);  // quiet noise
        }
        pending -= n;
        out.samples = n;
        return out.missingSamples > 0 ? hal::Status::Overrun : hal::Status::Ok;
    }
    [[nodiscard]] int sampleRateHz() const override { return 16000; }
    int pending = 0;
    int pendingMissing = 0;

private:
    int phase_ = 0;
};

}  // namespace fakes
