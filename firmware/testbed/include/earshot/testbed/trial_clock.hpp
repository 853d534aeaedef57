// SPDX-License-Identifier: MIT
#pragma once
// A hal::Clock the caller sets: the trial's loop time (tick k at k * period, the audio sample
// clock), identical on the MCU and on the host.
#include <cstdint>

#include "hal/clock.hpp"

namespace earshot::testbed {

/// Loop time of the trial: tick k happens at k * period (the audio sample clock).
class TrialClock final : public hal::Clock {
public:
    TrialClock() = default;
    ~TrialClock() = default;
    void set(std::uint64_t nowUs) { nowUs_ = nowUs; }
    std::uint64_t nowUs() const override { return nowUs_; }

private:
    std::uint64_t nowUs_ = 0;
};

}  // namespace earshot::testbed
