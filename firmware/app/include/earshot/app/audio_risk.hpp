// SPDX-License-Identifier: MIT
#pragma once
// Drains an AudioSource into a jackhammer detector once per tick and gives the loop its risk z.
// Detector is any type with the detector interface of firmware/core audio (PaperDetector,
// RobustDetector): process(const int16_t*, int, sink), noteMissing(int, sink), state().
// A template, not a port, because the detector is core code with no virtual interface.
// A multichannel source (up to kMaxChannels microphones, interleaved) is mixed to mono for the
// detector: the mean of each frame, rounded to nearest with ties away from zero.
#include <array>
#include <cstdint>

#include "earshot/app/risk_sample.hpp"
#include "earshot/math/saturate.hpp"
#include "hal/audio_source.hpp"

namespace earshot::app {

struct AudioRiskFaults {
    std::uint32_t readErrors = 0;      ///< source Error: z keeps its last value
    std::uint32_t overruns = 0;        ///< source lost samples (told to the detector)
    std::uint32_t missingSamples = 0;  ///< total samples lost
    std::uint32_t backlogTicks = 0;    ///< ticks that left samples pending (chunk budget used up)
    std::uint32_t stallTicks = 0;      ///< ticks with z forced to 1 because the audio stopped
    std::uint32_t failSafeTicks = 0;   ///< ticks with the detector's fail-safe forcing z = 1
    std::uint32_t channelErrors = 0;   ///< ticks the source had 0 or more than kMaxChannels channels: z = 1
};

template <class Detector, int kChunkSamples = 256, int kMaxChunksPerTick = 64, int kMaxChannels = 1>
class AudioRisk {
    static_assert(kMaxChannels >= 1);

public:
    /// @param stallTimeoutTicks  ticks in a row without a sample (nor a reported loss) after
    ///        which the audio counts as stopped: z = 1 and faulted() until samples flow again.
    ///        The detector cannot see this case itself (no hops happen), hence this watchdog.
    AudioRisk(hal::AudioSource& source, Detector& detector, int stallTimeoutTicks = 3)
        : source_(source), detector_(detector), stallTimeoutTicks_(stallTimeoutTicks < 1 ? 1 : stallTimeoutTicks) {}

    /// Reads at most kMaxChunksPerTick chunks (bounded work per tick) and returns this tick's
    /// risk for ControlLoop::tick: z = state(), or 1 while the audio is stalled, and faulted().
    RiskSample update() {
        const int channels = source_.channels();
        if (channels < 1 || channels > kMaxChannels) {
            // A source this stage cannot mix: nothing is read, the hazard is assumed.
            math::saturatingAdd(faults_.channelErrors);
            stalled_ = true;
            return RiskSample{1.0f, true};
        }
        bool heard = false;
        int chunk = 0;
        for (; chunk < kMaxChunksPerTick; ++chunk) {
            hal::AudioRead got{};
            const hal::Status status = source_.read(buffer_.data(), kChunkSamples * channels, got);
            if (status == hal::Status::Error) {
                math::saturatingAdd(faults_.readErrors);
                break;
            }
            if (got.missingSamples > 0) {
                heard = true;  // time advanced: the detector's own fail-safe handles the gap
                math::saturatingAdd(faults_.overruns);
                math::saturatingAdd(faults_.missingSamples, static_cast<std::uint32_t>(got.missingSamples));
                detector_.noteMissing(got.missingSamples, [this](const auto& hop) { this->onHop(hop); });
            }
            const int frames = got.samples / channels;
            if (frames <= 0) {
                break;
            }
            heard = true;
            const std::int16_t* mono = channels == 1 ? buffer_.data() : mixToMono(frames, channels);
            detector_.process(mono, frames, [this](const auto& hop) { this->onHop(hop); });
            if (frames < kChunkSamples) {
                break;  // drained
            }
        }
        if (chunk == kMaxChunksPerTick) {
            math::saturatingAdd(faults_.backlogTicks);
        }
        silentTicks_ = heard ? 0 : (silentTicks_ < stallTimeoutTicks_ ? silentTicks_ + 1 : silentTicks_);
        stalled_ = silentTicks_ >= stallTimeoutTicks_;
        if (stalled_) {
            math::saturatingAdd(faults_.stallTicks);
            return RiskSample{1.0f, true};
        }
        if (failSafe_) {
            math::saturatingAdd(faults_.failSafeTicks);
        }
        return RiskSample{detector_.state() != 0 ? 1.0f : 0.0f, failSafe_};
    }

    /// The audio path is faulted: stopped for stallTimeoutTicks, or the detector's fail-safe
    /// (invalid or missing samples beyond its fault timeout) holds z = 1. ControlLoop::tick
    /// takes this flag with z (RiskSample) and counts it (RiskFaults::audioFault).
    [[nodiscard]] bool faulted() const { return stalled_ || failSafe_; }
    [[nodiscard]] bool stalled() const { return stalled_; }
    [[nodiscard]] const AudioRiskFaults& faults() const { return faults_; }
    [[nodiscard]] std::uint32_t hops() const { return hops_; }

private:
    // The frame means into mono_, rounded to nearest, ties away from zero (exact in integers).
    const std::int16_t* mixToMono(int frames, int channels) {
        for (int f = 0; f < frames; ++f) {
            int sum = 0;
            for (int c = 0; c < channels; ++c) {
                sum += buffer_[static_cast<std::size_t>(f * channels + c)];
            }
            const int magnitude = (2 * (sum < 0 ? -sum : sum) + channels) / (2 * channels);
            mono_[static_cast<std::size_t>(f)] = static_cast<std::int16_t>(sum < 0 ? -magnitude : magnitude);
        }
        return mono_.data();
    }

    template <class Hop>
    void onHop(const Hop& hop) {
        math::saturatingAdd(hops_);
        failSafe_ = hop.fault == 2;  // HopReport: 2 = fail-safe active
    }

    hal::AudioSource& source_;
    Detector& detector_;
    std::array<std::int16_t, kChunkSamples * kMaxChannels> buffer_{};
    std::array<std::int16_t, kMaxChannels == 1 ? 1 : kChunkSamples> mono_{};
    AudioRiskFaults faults_{};
    std::uint32_t hops_ = 0;
    int stallTimeoutTicks_;
    int silentTicks_ = 0;
    bool stalled_ = false;
    bool failSafe_ = false;
};

}  // namespace earshot::app
