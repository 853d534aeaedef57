// SPDX-License-Identifier: MIT
#pragma once
// hal::AudioSource over an audio file or stream, released in step with simulated time: after
// advanceTo(t) exactly the samples with index < floor(t * rate) have become readable, so a
// controller ticking at any rate sees the same audio a real-time microphone would deliver.
#include <cstdint>
#include <vector>

#include "hal/audio_source.hpp"
#include "hal/host/audio_input.hpp"

namespace hal::host {

class TimedAudioSource final : public hal::AudioSource {
public:
    /// `input` must be open and outlive this object.
    explicit TimedAudioSource(AudioInput& input);

    /// Makes the samples up to simulated time t (seconds from the file start) readable.
    void advanceTo(double simTimeS);
    /// Same in integer ticks (drift-free): samples due by tick k at tickHz ticks per second.
    void advanceToTick(std::int64_t tick, int tickHz);

    [[nodiscard]] hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override;
    [[nodiscard]] int sampleRateHz() const override;
    /// True once the file is exhausted and everything has been read.
    [[nodiscard]] bool finished() const;

private:
    void fill(std::int64_t due);
    AudioInput& input_;
    std::vector<float> pending_;  // samples released but not yet read
    std::size_t pendingRead_ = 0;
    std::int64_t released_ = 0;
    bool eof_ = false;
};

}  // namespace hal::host
