// SPDX-License-Identifier: MIT
// Host side of the processor-in-the-loop test: the same PilTrial (same core, app, detector and
// plant code, same generated trial data and clip) compiled natively, with host ports: the clip
// array as the audio source and stdout as telemetry. Prints exactly the lines the firmware
// prints over semihosting; tools/fw/pil_compare.py compares the two runs tick by tick.
#include <cstdint>
#include <cstdio>

#include "earshot/testbed/line_buffer.hpp"
#include "earshot/testbed/pil_trial.hpp"
#include "earshot/testbed/unicycle_plant.hpp"
#include "hal/audio_source.hpp"
#include "hal/telemetry.hpp"

namespace {

using namespace earshot::testbed;

/// The clip, released up to a horizon (as the firmware's DMA source).
class ClipAudioSource final : public hal::AudioSource {
public:
    ClipAudioSource(const std::int16_t* clip, std::uint32_t samples, int rateHz)
        : clip_(clip), samples_(samples), rateHz_(rateHz) {}
    ~ClipAudioSource() = default;
    void setHorizon(std::uint32_t horizon) { horizon_ = horizon < samples_ ? horizon : samples_; }
    hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override {
        out = hal::AudioRead{};
        const std::uint32_t allowed = horizon_ > position_ ? horizon_ - position_ : 0u;
        const std::uint32_t want = capacity > 0 ? static_cast<std::uint32_t>(capacity) : 0u;
        const std::uint32_t n = want < allowed ? want : allowed;
        for (std::uint32_t i = 0; i < n; ++i) {
            buffer[i] = clip_[position_ + i];
        }
        position_ += n;
        out.samples = static_cast<int>(n);
        return hal::Status::Ok;
    }
    int sampleRateHz() const override { return rateHz_; }

private:
    const std::int16_t* clip_;
    std::uint32_t samples_;
    int rateHz_;
    std::uint32_t horizon_ = 0;
    std::uint32_t position_ = 0;
};

class StdoutTelemetry final : public hal::Telemetry {
public:
    StdoutTelemetry() = default;
    ~StdoutTelemetry() = default;
    hal::Status publish(const hal::TelemetryRecord& record) override {
        LineBuffer line;
        formatTelemetry(record, line);
        return std::fputs(line.terminated(), stdout) >= 0 ? hal::Status::Ok : hal::Status::Error;
    }
};

}  // namespace

int main() {
    ClipAudioSource audio(trialClip(), trialClipSamples(), trialSampleRateHz());
    UnicyclePlant plant(trialStartState(), trialDtS());
    StdoutTelemetry telemetry;
    TrialClock execClock;  // execution time is not measured on the host reference
    static PilTrial trial(audio, execClock, plant, telemetry);
    bool running = true;
    bool starved = false;
    while (running) {
        const std::uint32_t due = trial.nextTickSample();
        if (due > trialClipSamples()) {
            starved = true;
            break;
        }
        audio.setHorizon(due);
        trial.pumpAudio();
        running = trial.tick();
    }
    const TrialSummary summary = trial.summary();
    LineBuffer line;
    formatSummary(summary, line);
    std::fputs(line.terminated(), stdout);
    return (summary.passed() && !starved) ? 0 : 1;
}
