// SPDX-License-Identifier: MIT
// Board main of the processor-in-the-loop trial: the composition root, the only place that
// names the concrete implementations. A 1 ms SysTick interrupt plays the audio DMA (16 samples
// of the flash clip per interrupt into the ring) and drives the clock; thread mode drains the
// ring into the detector and runs the control loop every 100 ms of audio. Telemetry goes out
// over semihosting; the exit status is 0 when the trial passes (TrialSummary::passed).
#include <cstdint>

#include "board/audio_dma.hpp"
#include "board/console.hpp"
#include "board/semihost_telemetry.hpp"
#include "board/systick.hpp"
#include "board/systick_clock.hpp"
#include "earshot/testbed/pil_trial.hpp"
#include "earshot/testbed/unicycle_plant.hpp"
#include "earshot/timing/control_period.hpp"

namespace {

using namespace earshot::mps2;
using namespace earshot::testbed;

constexpr std::uint32_t kDmaPeriodUs = 1000;

AudioRing gRing;
ClipDma gDma(trialClip(), trialClipSamples(), gRing,
             static_cast<std::uint32_t>(earshot::samplesArrivedBy(kDmaPeriodUs,
                                                                  static_cast<std::uint32_t>(trialSampleRateHz()))));
SysTickClock gClock;

}  // namespace

extern "C" void SysTick_Handler() {
    gDma.onInterrupt();
    gClock.onTick();
}

int main() {
    static DmaAudioSource audio(gRing, gDma, trialSampleRateHz());
    static UnicyclePlant plant(trialStartState(), trialDtS());
    static SemihostTelemetry telemetry;
    static PilTrial trial(audio, gClock, plant, telemetry);

    startPeriodicTick(kDmaPeriodUs);
    bool running = true;
    bool starved = false;
    // Instructions of the control tick (ControlLoop::tick with telemetry + plant step) and of the
    // audio drained for it, from the SysTick counts (an interrupt that lands inside is included).
    std::uint64_t tickMax = 0;
    std::uint64_t tickTotal = 0;
    std::uint32_t tickCount = 0;
    while (running) {
        const std::uint32_t due = trial.nextTickSample();
        while (gDma.produced() < due) {
            if (gDma.exhausted()) {
                starved = true;
                break;
            }
            audio.setHorizon(gDma.produced());
            trial.pumpAudio();
            waitForInterrupt();
        }
        if (starved) {
            break;
        }
        audio.setHorizon(due);
        trial.pumpAudio();
        const std::uint64_t before = gClock.nowCounts();
        running = trial.tick();
        const std::uint64_t insns = (gClock.nowCounts() - before) * kInstructionsPerTick;
        tickMax = insns > tickMax ? insns : tickMax;
        tickTotal += insns;
        ++tickCount;
    }
    stopTick();

    const TrialSummary summary = trial.summary();
    Line line;
    formatSummary(summary, line);
    line.flush();
    line.text("MCU control_tick_insns max=")
        .u32(static_cast<std::uint32_t>(tickMax))
        .text(" mean=")
        .u32(tickCount > 0 ? static_cast<std::uint32_t>(tickTotal / tickCount) : 0u)
        .text(" (ControlLoop::tick incl. semihosting telemetry formatting + plant; instructions, not cycles)");
    line.flush();
    line.text("MCU stack_used=")
        .u32(earshot_stack_high_water())
        .text(" of ")
        .u32(earshot_stack_reserved())
        .text(" audio_dropped=")
        .u32(gDma.dropped())
        .text(" clip_exhausted=")
        .u32(starved ? 1u : 0u);
    line.flush();
    return (summary.passed() && !starved && gDma.dropped() == 0u) ? 0 : 1;
}
