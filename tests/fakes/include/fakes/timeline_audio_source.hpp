// SPDX-License-Identifier: MIT
#pragma once
// An AudioSource over samples held in memory, released in step with a clock: by simulated time t
// exactly floor(t * rate) samples (after the start offset) have "arrived", as from a microphone
// DMA. Past the end of the recording it delivers nothing (Ok, 0 samples).
#include <cstdint>
#include <vector>

#include "hal/audio_source.hpp"
#include "hal/clock.hpp"

namespace fakes {

class TimelineAudioSource final : public hal::AudioSource {
public:
    /// @param samples     the whole recording (kept by reference; must outlive the source)
    /// @param startSample sample played at simulated time 0 (the scenario's audio offset)
    TimelineAudioSource(const std::vector<std::int16_t>& samples, int sampleRateHz, const hal::Clock& clock,
                        std::int64_t startSample = 0)
        : samples_(samples), rateHz_(sampleRateHz), clock_(clock), start_(startSample) {}

    [[nodiscard]] hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override;
    [[nodiscard]] int sampleRateHz() const override { return rateHz_; }
    /// Samples delivered so far.
    [[nodiscard]] std::int64_t delivered() const { return delivered_; }

private:
    const std::vector<std::int16_t>& samples_;
    int rateHz_;
    const hal::Clock& clock_;
    std::int64_t start_;
    std::int64_t delivered_ = 0;
};

}  // namespace fakes
