// SPDX-License-Identifier: MIT
#pragma once
// Instruction measurement helpers shared by the benchmark firmwares.
#include <cstdint>

#include "board/console.hpp"
#include "board/systick.hpp"

namespace earshot::mps2 {

/// Checks that SysTick really counts instructions (QEMU -icount shift=0): a 2N-instruction
/// loop must read N*2/kInstructionsPerTick counts. Prints the result; false if not.
inline bool calibrateInstructionCounter(InstructionCounter& counter) {
    constexpr std::uint32_t kIterations = 100000u;  // 200,000 instructions
    counter.start();
    const std::uint32_t before = counter.now();
    spinInstructions(kIterations);
    const std::uint32_t after = counter.now();
    const std::uint32_t insns = InstructionCounter::toInstructions(InstructionCounter::elapsedTicks(before, after));
    const std::uint32_t expected = 2u * kIterations;
    const bool ok = insns + 2u * kInstructionsPerTick >= expected && insns <= expected + 2u * kInstructionsPerTick;
    Line line;
    line.text("calibration: 200000-instruction loop read ")
        .u32(insns)
        .text(" instructions (")
        .u32(kInstructionsPerTick)
        .text(" per SysTick count) ")
        .text(ok ? "ok" : "FAIL: is -icount shift=0 on?");
    line.flush();
    return ok;
}

/// Instructions `work()` takes, on a freshly started counter (+-kInstructionsPerTick).
template <class Work>
[[gnu::always_inline]] inline std::uint32_t countInstructions(InstructionCounter& counter, Work&& work) {
    counter.start();
    const std::uint32_t before = counter.now();
    work();
    const std::uint32_t after = counter.now();
    return InstructionCounter::toInstructions(InstructionCounter::elapsedTicks(before, after));
}

/// A benchmark firmware's main: 2 when the counter is not counting instructions, else
/// body(counter)'s exit status.
template <class Body>
[[gnu::always_inline]] inline int runBenchmark(Body&& body) {
    InstructionCounter counter;
    if (!calibrateInstructionCounter(counter)) {
        return 2;
    }
    return body(counter);
}

}  // namespace earshot::mps2
