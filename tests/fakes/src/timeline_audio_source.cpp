// SPDX-License-Identifier: MIT
#include "fakes/timeline_audio_source.hpp"

#include <algorithm>

namespace fakes {

hal::Status TimelineAudioSource::read(std::int16_t* buffer, int capacity, hal::AudioRead& out) {
    out = hal::AudioRead{};
    if (buffer == nullptr || capacity <= 0) {
        return hal::Status::Error;
    }
    // Integer arithmetic: samples arrived by now = floor(nowUs * rate / 1e6).
    const std::int64_t arrived =
        static_cast<std::int64_t>(clock_.nowUs() * static_cast<std::uint64_t>(rateHz_) / 1000000u);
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
