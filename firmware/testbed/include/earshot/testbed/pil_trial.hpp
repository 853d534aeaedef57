// SPDX-License-Identifier: MIT
#pragma once
// The fixed processor-in-the-loop trial (paper-s2 compiled in by tools/fw/gen_trial.py): the
// app's ControlLoop and AudioRisk with the RobustDetector, closed through the on-target plant.
// Portable: the firmware (hal/mps2/src/main_trial.cpp) and the host PIL reference
// (tests/pil/host) run this same code; only the ports passed in differ. Per tick k:
//   1. the caller makes the audio up to sample k * samplesPerTick available and calls
//      pumpAudio() (it may also call it earlier, any number of times: the detector is fed
//      sample by sample, so the chunking does not change its state);
//   2. tick(): ControlLoop::tick(z) at t = k * period, then the plant integrates one period.
#include <cstdint>
#include <cstring>

#include "earshot/app/audio_risk.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "earshot/testbed/line_buffer.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"
#include "hal/audio_source.hpp"
#include "hal/clock.hpp"
#include "hal/telemetry.hpp"

namespace earshot::testbed {

/// RobustDetector plus an FNV-1a hash of every hop report's cues (IEEE bits), so the PIL test
/// can tell whether the detector's float maths (which calls libm: log10f, expf, powf, cosf) came
/// out bit for bit the same on the MCU (newlib) and the host (glibc), not only its z output.
class HashedRobustDetector {
public:
    explicit HashedRobustDetector(const audio::RobustConfig& config) : detector_(config) {}

    template <class Sink>
    void process(const std::int16_t* samples, int count, Sink&& sink) {
        detector_.process(samples, count, [this, &sink](const audio::HopReport& hop) {
            mix(hop);
            sink(hop);
        });
    }
    template <class Sink>
    void noteMissing(int samples, Sink&& sink) {
        detector_.noteMissing(samples, [this, &sink](const audio::HopReport& hop) {
            mix(hop);
            sink(hop);
        });
    }
    [[nodiscard]] std::uint8_t state() const { return detector_.state(); }
    [[nodiscard]] std::uint32_t faultCount() const { return detector_.faultCount(); }
    [[nodiscard]] std::uint32_t cueHash() const { return hash_; }
    /// Hash of the per-hop decisions only (state, fault flag): equal means the same z at every hop.
    [[nodiscard]] std::uint32_t stateHash() const { return stateHash_; }

private:
    void mixWord(std::uint32_t word) {
        for (int i = 0; i < 4; ++i) {
            hash_ = (hash_ ^ ((word >> (8 * i)) & 0xffu)) * 16777619u;
        }
    }
    void mixFloat(float value) {
        std::uint32_t bits = 0;
        std::memcpy(&bits, &value, sizeof bits);
        mixWord(bits);
    }
    void mix(const audio::HopReport& hop) {
        mixFloat(hop.snrDb);
        mixFloat(hop.periodicity);
        mixFloat(hop.impulsiveness);
        mixFloat(hop.score);
        mixFloat(hop.rms);
        mixFloat(hop.floorRms);
        const std::uint32_t decision =
            static_cast<std::uint32_t>(hop.state) | (static_cast<std::uint32_t>(hop.fault) << 8);
        mixWord(decision);
        stateHash_ = (stateHash_ ^ decision) * 16777619u;
    }

    audio::RobustDetector detector_;
    std::uint32_t hash_ = 2166136261u;
    std::uint32_t stateHash_ = 2166136261u;
};

struct TrialSummary {
    std::uint32_t ticks = 0;
    bool goalReached = false;
    float minClearanceM = 1e9f;  ///< min over ticks and obstacles of |p - c| - r (physical radius)
    std::uint32_t riskOnTicks = 0;
    std::uint32_t infeasibleTicks = 0;
    std::uint32_t filterInvalid = 0;
    std::uint32_t audioOverruns = 0;
    std::uint32_t detectorFaults = 0;
    std::uint32_t detectorHops = 0;
    std::uint32_t cueHash = 0;    ///< HashedRobustDetector::cueHash over the whole run
    std::uint32_t stateHash = 0;  ///< HashedRobustDetector::stateHash over the whole run
    UnicycleState finalState{};
    /// The trial passes: goal reached in time, never inside an obstacle, no faults.
    [[nodiscard]] bool passed() const {
        return goalReached && minClearanceM > 0.0f && filterInvalid == 0 && audioOverruns == 0 && detectorFaults == 0;
    }
};

/// Initial plant state and loop configuration from the generated trial data.
[[nodiscard]] UnicycleState trialStartState();
[[nodiscard]] app::LoopConfig trialLoopConfig();
[[nodiscard]] float trialDtS();
[[nodiscard]] std::uint32_t trialSamplesPerTick();
[[nodiscard]] const std::int16_t* trialClip();
[[nodiscard]] std::uint32_t trialClipSamples();
[[nodiscard]] int trialSampleRateHz();
[[nodiscard]] const char* trialName();

class PilTrial {
public:
    PilTrial(hal::AudioSource& audio, const hal::Clock& execClock, UnicyclePlant& plant, hal::Telemetry& telemetry);

    /// Drains the audio available now into the detector.
    void pumpAudio() { risk_ = audioRisk_.update(); }
    /// Runs tick k (see above); false once the trial is over (goal reached or time limit).
    bool tick();
    /// Samples that must have arrived before the next tick.
    [[nodiscard]] std::uint32_t nextTickSample() const { return ticks_ * samplesPerTick_; }
    [[nodiscard]] TrialSummary summary() const;

private:
    TrialClock clock_;
    HashedRobustDetector detector_;
    app::AudioRisk<HashedRobustDetector> audioRisk_;
    UnicyclePlant& plant_;
    app::ControlLoop loop_;
    std::uint32_t samplesPerTick_;
    std::uint32_t periodUs_;
    std::uint32_t maxTicks_;
    std::uint32_t ticks_ = 0;
    app::RiskSample risk_{};
    bool done_ = false;
    bool goalReached_ = false;
    float minClearanceM_ = 1e9f;
    std::uint32_t riskOnTicks_ = 0;
};

/// One telemetry line: "T tick x y v theta z a omega status wp" with every float as its IEEE
/// bits in hex (exact), then x and y in metres for humans.
void formatTelemetry(const hal::TelemetryRecord& record, LineBuffer& line);
/// The summary line ("TRIAL ...") both sides print.
void formatSummary(const TrialSummary& summary, LineBuffer& line);

}  // namespace earshot::testbed
