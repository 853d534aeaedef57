// SPDX-License-Identifier: MIT
#pragma once
// SysTick as a deterministic instruction counter (QEMU with -icount shift=0: every retired
// instruction advances virtual time by 1 ns, and SysTick counts the CPU clock), and as the
// periodic interrupt that plays the role of the audio DMA. Instructions are not cycles.
#include <cstdint>

#ifndef EARSHOT_CPU_HZ
#error "EARSHOT_CPU_HZ (the board's SysTick clock) must be defined by the build"
#endif

namespace earshot::mps2 {

struct SysTickRegs {
    volatile std::uint32_t csr;
    volatile std::uint32_t rvr;
    volatile std::uint32_t cvr;
    volatile std::uint32_t calib;
};

inline SysTickRegs& sysTick() { return *reinterpret_cast<SysTickRegs*>(0xE000E010u); }

inline constexpr std::uint32_t kCpuHz = EARSHOT_CPU_HZ;
/// Instructions per SysTick count under -icount shift=0 (1 insn = 1 ns): 40 at 25 MHz, 50 at 20 MHz.
inline constexpr std::uint32_t kInstructionsPerTick = 1000000000u / kCpuHz;
inline constexpr std::uint32_t kCounterMask = 0x00FFFFFFu;

/// Free-running 24-bit down-counter, no interrupt. Regions must stay under ~16.7 M counts.
class InstructionCounter {
public:
    void start() {
        sysTick().csr = 0u;
        sysTick().rvr = kCounterMask;
        sysTick().cvr = 0u;
        sysTick().csr = 0x5u;  // ENABLE | CLKSOURCE=CPU, TICKINT off
    }
    [[nodiscard]] std::uint32_t now() const { return sysTick().cvr; }
    /// SysTick counts elapsed between two now() readings (the counter counts down).
    [[nodiscard]] static std::uint32_t elapsedTicks(std::uint32_t before, std::uint32_t after) {
        return (before - after) & kCounterMask;
    }
    [[nodiscard]] static std::uint32_t toInstructions(std::uint32_t ticks) { return ticks * kInstructionsPerTick; }
};

/// Periodic SysTick interrupt every `periodUs` microseconds of (virtual) time.
inline void startPeriodicTick(std::uint32_t periodUs) {
    sysTick().csr = 0u;
    sysTick().rvr = (kCpuHz / 1000000u) * periodUs - 1u;
    sysTick().cvr = 0u;
    sysTick().csr = 0x7u;  // ENABLE | TICKINT | CLKSOURCE=CPU
}

inline void stopTick() { sysTick().csr = 0u; }

/// Sleeps until the next interrupt (QEMU's -icount sleep=off skips the idle time).
inline void waitForInterrupt() { __asm volatile("wfi" ::: "memory"); }

/// Runs exactly 2*iterations + a few instructions (subs/bne loop), for calibration.
inline void spinInstructions(std::uint32_t iterations) {
    __asm volatile(
        "1: subs %0, %0, #1\n\t"
        "bne 1b"
        : "+r"(iterations)
        :
        : "cc");
}

}  // namespace earshot::mps2
