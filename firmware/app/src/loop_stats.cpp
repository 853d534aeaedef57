// SPDX-License-Identifier: MIT
#include "earshot/app/loop_stats.hpp"

namespace earshot::app {

void DurationStats::add(std::uint32_t durationUs) {
    if (count_ == 0xffffffffu) {
        return;  // saturate: statistics over 2^32 ticks stay as they are
    }
    ++count_;
    min_ = durationUs < min_ ? durationUs : min_;
    max_ = durationUs > max_ ? durationUs : max_;
    const float x = static_cast<float>(durationUs);
    const float delta = x - mean_;
    mean_ += delta / static_cast<float>(count_);
    m2_ += delta * (x - mean_);
}

float DurationStats::varianceUs2() const {
    if (count_ < 2) {
        return 0.0f;
    }
    return m2_ / static_cast<float>(count_ - 1);
}

}  // namespace earshot::app
