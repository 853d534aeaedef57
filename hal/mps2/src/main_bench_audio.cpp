// SPDX-License-Identifier: MIT
// Instructions per second of 16 kHz audio for the RobustDetector (the trial's detector), counted
// with SysTick under QEMU -icount shift=0 over every whole second of the trial clip (jackhammer
// on and off), fed in 64-sample blocks as the audio path delivers it. Exit status: 0 when the
// worst second is <= 2,000,000 instructions, 1 when over, 2 when the counter is not counting
// instructions. Instructions are not cycles (see docs/firmware.md).
#include <cstdint>

#include "board/console.hpp"
#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "earshot/testbed/pil_trial.hpp"

namespace {

using earshot::mps2::InstructionCounter;
using earshot::mps2::Line;

constexpr std::uint32_t kTargetPerSecond = 2000000u;
constexpr int kBlock = 64;

earshot::audio::RobustDetector gDetector;
volatile std::uint32_t gOnHops = 0;

}  // namespace

int main() {
    return earshot::mps2::runBenchmark([](InstructionCounter& counter) {
        const std::int16_t* clip = earshot::testbed::trialClip();
        const std::uint32_t rate = static_cast<std::uint32_t>(earshot::testbed::trialSampleRateHz());
        const std::uint32_t seconds = earshot::testbed::trialClipSamples() / rate;
        std::uint32_t worst = 0;
        std::uint32_t worstSecond = 0;
        std::uint64_t total = 0;
        std::uint32_t hops = 0;
        for (std::uint32_t s = 0; s < seconds; ++s) {
            const std::int16_t* second = clip + static_cast<std::uint64_t>(s) * rate;
            const std::uint32_t insns = earshot::mps2::countInstructions(counter, [&] {
                for (std::uint32_t i = 0; i + kBlock <= rate; i += kBlock) {
                    gDetector.process(second + i, kBlock, [&hops](const earshot::audio::HopReport& hop) {
                        ++hops;
                        gOnHops = gOnHops + hop.state;
                    });
                }
            });
            total += insns;
            if (insns > worst) {
                worst = insns;
                worstSecond = s;
            }
        }
        const bool ok = seconds > 0 && worst <= kTargetPerSecond;
        Line line;
        line.text("audio-robust seconds=")
            .u32(seconds)
            .text(" hops=")
            .u32(hops)
            .text(" on_hops=")
            .u32(gOnHops)
            .text(" max_insns_per_s=")
            .u32(worst)
            .text(" (second ")
            .u32(worstSecond)
            .text(") mean_insns_per_s=")
            .u32(seconds > 0 ? static_cast<std::uint32_t>(total / seconds) : 0u)
            .text(" target=")
            .u32(kTargetPerSecond)
            .text(ok ? " ok" : " OVER")
            .text(" detector_bytes=")
            .u32(sizeof gDetector)
            .text(" (instructions, not cycles)");
        line.flush();
        return ok ? 0 : 1;
    });
}
