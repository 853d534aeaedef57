// SPDX-License-Identifier: MIT
#pragma once
// Audio port: mono 16-bit PCM at a fixed rate, delivered into the caller's buffer.
#include <cstdint>

#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

struct AudioRead {
    int samples = 0;         ///< samples written to the buffer
    int missingSamples = 0;  ///< samples the source lost before these (overrun, dropped DMA block)
};

class AudioSource : public Port {
public:
    /// Copies up to `capacity` of the samples available now into `buffer`, oldest first, and
    /// returns at once (never waits for more). Ok with samples = 0 means nothing is pending.
    /// Overrun: samples were lost; `out.missingSamples` says how many (the detector is told).
    [[nodiscard]] virtual Status read(std::int16_t* buffer, int capacity, AudioRead& out) = 0;

    /// Sample rate [Hz], constant for the life of the source.
    [[nodiscard]] virtual int sampleRateHz() const = 0;

protected:
    AudioSource() = default;
    ~AudioSource() = default;
};

}  // namespace hal
