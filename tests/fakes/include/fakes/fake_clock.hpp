// SPDX-License-Identifier: MIT
#pragma once
// Clock fakes: a clock the test sets by hand, and one that advances on every read.
#include <cstdint>

#include "hal/clock.hpp"

namespace fakes {

/// Reads nowUs_, which the test sets or advances.
class FakeClock final : public hal::Clock {
public:
    [[nodiscard]] std::uint64_t nowUs() const override { return nowUs_; }
    std::uint64_t nowUs_ = 0;
};

/// Each nowUs() call advances by stepUs: a tick (two calls) appears to take stepUs.
class SteppingClock final : public hal::Clock {
public:
    [[nodiscard]] std::uint64_t nowUs() const override { return nowUs_ += stepUs; }
    mutable std::uint64_t nowUs_ = 0;
    std::uint64_t stepUs = 0;
};

}  // namespace fakes
