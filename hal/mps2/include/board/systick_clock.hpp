// SPDX-License-Identifier: MIT
#pragma once
// hal::Clock from the 1 ms SysTick interrupt plus the counter's sub-millisecond position. Under
// QEMU -icount shift=0 this is instruction time (1 instruction = 1 ns), not real time.
#include <atomic>
#include <cstdint>

#include "board/systick.hpp"
#include "hal/clock.hpp"

namespace earshot::mps2 {

class SysTickClock final : public hal::Clock {
public:
    static constexpr std::uint32_t kPeriodUs = 1000;
    SysTickClock() = default;
    ~SysTickClock() = default;

    /// Interrupt context: one period elapsed.
    void onTick() { millis_.store(millis_.load(std::memory_order_relaxed) + 1u, std::memory_order_release); }

    /// Elapsed CPU-clock counts since start (instructions under -icount shift=0, times
    /// kInstructionsPerTick): interrupt count x period + position in the current period.
    [[nodiscard]] std::uint64_t nowCounts() const {
        std::uint32_t before = 0;
        std::uint32_t count = 0;
        std::uint32_t after = millis_.load(std::memory_order_acquire);
        do {
            before = after;
            count = sysTick().cvr;
            after = millis_.load(std::memory_order_acquire);
        } while (before != after);
        const std::uint32_t reload = sysTick().rvr;
        return static_cast<std::uint64_t>(before) * (reload + 1u) + (reload - count);
    }

    std::uint64_t nowUs() const override {
        std::uint32_t before = 0;
        std::uint32_t count = 0;
        std::uint32_t after = millis_.load(std::memory_order_acquire);
        do {  // re-read if the interrupt fired in between
            before = after;
            count = sysTick().cvr;
            after = millis_.load(std::memory_order_acquire);
        } while (before != after);
        const std::uint32_t reload = sysTick().rvr;
        const std::uint32_t intoPeriod = (reload - count) / (kCpuHz / 1000000u);
        return static_cast<std::uint64_t>(before) * kPeriodUs + intoPeriod;
    }

private:
    std::atomic<std::uint32_t> millis_{0};
};

}  // namespace earshot::mps2
