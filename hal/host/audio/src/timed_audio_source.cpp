// SPDX-License-Identifier: MIT
#include "hal/host/timed_audio_source.hpp"

#include <cmath>

namespace hal::host {

TimedAudioSource::TimedAudioSource(AudioInput& input) : input_(input) {}

int TimedAudioSource::sampleRateHz() const { return input_.info().sampleRateHz; }

void TimedAudioSource::advanceTo(double simTimeS) {
    if (!(simTimeS > 0.0)) {
        return;
    }
    fill(static_cast<std::int64_t>(std::floor(simTimeS * static_cast<double>(sampleRateHz()) + 1e-9)));
}

void TimedAudioSource::advanceToTick(std::int64_t tick, int tickHz) {
    fill(samplesDueAtTick(tick, sampleRateHz(), tickHz));
}

void TimedAudioSource::fill(std::int64_t due) {
    if (pendingRead_ > 0 && pendingRead_ == pending_.size()) {
        pending_.clear();
        pendingRead_ = 0;
    }
    while (!eof_ && released_ < due) {
        const std::int64_t want64 = due - released_ < 65536 ? due - released_ : 65536;
        const int want = static_cast<int>(want64);
        const std::size_t old = pending_.size();
        pending_.resize(old + static_cast<std::size_t>(want));
        const int got = input_.read(pending_.data() + old, want);
        pending_.resize(old + static_cast<std::size_t>(got > 0 ? got : 0));
        if (got <= 0) {
            eof_ = true;
            break;
        }
        released_ += got;
    }
}

hal::Status TimedAudioSource::read(std::int16_t* buffer, int capacity, hal::AudioRead& out) {
    out = hal::AudioRead{};
    if (!input_.ok()) {
        return hal::Status::Error;
    }
    if (buffer == nullptr || capacity <= 0) {
        return hal::Status::Ok;
    }
    int n = 0;
    while (n < capacity && pendingRead_ < pending_.size()) {
        const float x = pending_[pendingRead_++];
        // int16 conversion with saturation; NaN maps to 0 (an int16 port cannot carry it).
        float scaled = std::isfinite(x) ? x * 32768.0f : 0.0f;
        scaled = scaled > 32767.0f ? 32767.0f : (scaled < -32768.0f ? -32768.0f : scaled);
        buffer[n++] = static_cast<std::int16_t>(std::lrint(scaled));
    }
    out.samples = n;
    return hal::Status::Ok;
}

bool TimedAudioSource::finished() const { return eof_ && pendingRead_ >= pending_.size(); }

}  // namespace hal::host
