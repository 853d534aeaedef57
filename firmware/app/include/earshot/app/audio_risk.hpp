// SPDX-License-Identifier: MIT
#pragma once
// Drains an AudioSource into a jackhammer detector once per tick and gives the loop its risk z.
// Detector is any type with the detector interface of firmware/core audio (PaperDetector,
// RobustDetector): process(const int16_t*, int, sink), noteMissing(int, sink), state().
// A template, not a port, because the detector is core code with no virtual interface.
#include <array>
#include <cstdint>

#include "hal/audio_source.hpp"

namespace earshot::app {

struct AudioRiskFaults {
    std::uint32_t readErrors = 0;      ///< source Error: z keeps its last value
    std::uint32_t overruns = 0;        ///< source lost samples (told to the detector)
    std::uint32_t missingSamples = 0;  ///< total samples lost
    std::uint32_t backlogTicks = 0;    ///< ticks that left samples pending (chunk budget used up)
};

template <class Detector, int kChunkSamples = 256, int kMaxChunksPerTick = 64>
class AudioRisk {
public:
    AudioRisk(hal::AudioSource& source, Detector& detector) : source_(source), detector_(detector) {}

    /// Reads at most kMaxChunksPerTick chunks (bounded work per tick) and returns z = state().
    float update() {
        int chunk = 0;
        for (; chunk < kMaxChunksPerTick; ++chunk) {
            hal::AudioRead got{};
            const hal::Status status = source_.read(buffer_.data(), kChunkSamples, got);
            if (status == hal::Status::Error) {
                ++faults_.readErrors;
                break;
            }
            if (got.missingSamples > 0) {
                ++faults_.overruns;
                faults_.missingSamples += static_cast<std::uint32_t>(got.missingSamples);
                detector_.noteMissing(got.missingSamples, [this](const auto& hop) { this->onHop(hop); });
            }
            if (got.samples <= 0) {
                break;
            }
            detector_.process(buffer_.data(), got.samples, [this](const auto& hop) { this->onHop(hop); });
            if (got.samples < kChunkSamples) {
                break;  // drained
            }
        }
        if (chunk == kMaxChunksPerTick) {
            ++faults_.backlogTicks;
        }
        return detector_.state() != 0 ? 1.0f : 0.0f;
    }

    [[nodiscard]] const AudioRiskFaults& faults() const { return faults_; }
    [[nodiscard]] std::uint32_t hops() const { return hops_; }

private:
    template <class Hop>
    void onHop(const Hop& /*hop*/) {
        ++hops_;
    }

    hal::AudioSource& source_;
    Detector& detector_;
    std::array<std::int16_t, kChunkSamples> buffer_{};
    AudioRiskFaults faults_{};
    std::uint32_t hops_ = 0;
};

}  // namespace earshot::app
