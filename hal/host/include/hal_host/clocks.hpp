// SPDX-License-Identifier: MIT
#pragma once
// Host clocks: simulated time (advanced by the simulator) and the wall clock (steady_clock).
#include <cstdint>

#include "hal/clock.hpp"

namespace hal::host {

/// Simulated monotonic time. Only the simulator advances it.
class SimClock final : public Clock {
public:
    explicit SimClock(std::uint64_t startUs = 0) : nowUs_(startUs) {}
    [[nodiscard]] std::uint64_t nowUs() const override { return nowUs_; }
    void advance(std::uint64_t deltaUs) { nowUs_ += deltaUs; }
    void set(std::uint64_t nowUs) { nowUs_ = nowUs < nowUs_ ? nowUs_ : nowUs; }  // never backwards

private:
    std::uint64_t nowUs_;
};

/// std::chrono::steady_clock in microseconds (for execution-time statistics).
class WallClock final : public Clock {
public:
    WallClock() = default;
    [[nodiscard]] std::uint64_t nowUs() const override;
};

}  // namespace hal::host
