// SPDX-License-Identifier: MIT
#pragma once
// Audio port: 16-bit PCM at a fixed rate, 1 or more channels interleaved frame by frame,
// delivered into the caller's buffer.
#include <cstdint>

#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

struct AudioRead {
    int samples = 0;         ///< samples written to the buffer: channels() per frame, whole frames only
    int missingSamples = 0;  ///< frames the source lost before these (overrun, dropped DMA block)
};

class AudioSource : public Port {
public:
    /// Copies up to `capacity` samples of the frames available now into `buffer`, oldest first,
    /// interleaved (frame k holds samples k * channels() ... k * channels() + channels() - 1),
    /// and returns at once (never waits for more). Only whole frames are written. Ok with
    /// samples = 0 means nothing is pending. Overrun: frames were lost; `out.missingSamples`
    /// says how many (per channel: the time they covered, which the detector is told).
    [[nodiscard]] virtual Status read(std::int16_t* buffer, int capacity, AudioRead& out) = 0;

    /// Sample rate [Hz], constant for the life of the source.
    [[nodiscard]] virtual int sampleRateHz() const = 0;

    /// Channels per frame (microphones), constant for the life of the source.
    [[nodiscard]] virtual int channels() const { return 1; }

protected:
    AudioSource() = default;
    ~AudioSource() = default;
};

}  // namespace hal
