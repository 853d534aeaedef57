// SPDX-License-Identifier: MIT
#include "fakes/timeline_audio_source.hpp"

#include <algorithm>

#include "earshot/timing/control_period.hpp"

namespace fakes {

hal::Status TimelineAudioSource::read(std::int16_t* buffer, int capacity, hal::AudioRead& out) {
    out = hal::AudioRead{};
    if (buffer == nullptr || capacity <= 0) {
        return hal::Status::Error;
    }
    const std::int64_t arrived =
        static_cast<std::int64_t>(earshot::samplesArrivedBy(clock_.nowUs(), static_cast<std::uint32_t>(rateHz_)));
    const std::int64_t total = static_cast<std::int64_t>(samples_.size());
    const std::int64_t available = std::min(arrived, total - start_) - delivered_;
    if (available <= 0) {
        return hal::Status::Ok;
    }
    const int n = static_cast<int>(std::min<std::int64_t>(available, capacity));
    const std::int64_t from = start_ + delivered_;
    std::copy(samples_.begin() + from, samples_.begin() + from + n, buffer);
    delivered_ += n;
    out.samples = n;
    return hal::Status::Ok;
}

}  // namespace fakes
