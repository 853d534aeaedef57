// SPDX-License-Identifier: MIT
#pragma once
// hal::AudioSource over a live ALSA capture device (a microphone): interleaved S16_LE at the exact
// rate asked, read without blocking, channels averaged or one channel taken, delivered as mono
// int16. An overrun (or a suspend) restarts the stream and reports the samples it lost as
// missingSamples, so the detector's fail-safe sees the gap. Errors are one line naming the device.
// alsa-lib's own messages on stderr are silenced, process-wide from the first open() (its errors
// come back through open()'s error and lastErrorText() instead).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/audio_source.hpp"

struct _snd_pcm;  // alsa-lib's snd_pcm_t, kept out of this header

namespace hal::host {

struct AlsaCaptureConfig {
    std::string device = "default";  ///< ALSA PCM name: "default", "hw:1,0", "plughw:1", ...
    int rateHz = 16000;              ///< exact: a device that does not offer it is refused
    int channels = 1;                ///< channels captured (interleaved)
    int channel = -1;                ///< -1: average all channels to mono; k: take channel k only
    int periodFrames = 320;          ///< ALSA period (a hint: the device may choose another)
    int bufferPeriods = 8;           ///< ALSA buffer = bufferPeriods periods (hint as well)
};

class AlsaCapture final : public hal::AudioSource {
public:
    AlsaCapture() = default;
    ~AlsaCapture();

    /// Validates config, opens config.device for non-blocking capture, sets it up and starts it.
    /// False with a one-line error ("ALSA device 'NAME': what") if any step fails; a capture
    /// already open is closed first.
    [[nodiscard]] bool open(const AlsaCaptureConfig& config, std::string& error);
    void close();
    [[nodiscard]] bool isOpen() const { return pcm_ != nullptr; }

    /// Never blocks and never allocates. Ok with 0 samples: nothing captured since the last read.
    /// Overrun: the stream overran (or was suspended) and was restarted; missingSamples estimates
    /// the samples lost, and no samples come with it. Error: the read failed (not open, device
    /// gone, ...); counted in errors(), the reason in lastErrorText().
    [[nodiscard]] hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override;
    /// The configured rate (the device runs at exactly this rate); 0 when not open.
    [[nodiscard]] int sampleRateHz() const override { return isOpen() ? config_.rateHz : 0; }

    [[nodiscard]] const AlsaCaptureConfig& config() const { return config_; }
    /// The period and buffer sizes the device chose [frames].
    [[nodiscard]] int periodFrames() const { return periodFrames_; }
    [[nodiscard]] int bufferFrames() const { return bufferFrames_; }

    /// Since open(): restarts after an overrun or suspend, the samples they lost, failed reads.
    [[nodiscard]] std::uint64_t overruns() const { return overruns_; }
    [[nodiscard]] std::uint64_t missingSamples() const { return missingSamples_; }
    [[nodiscard]] std::uint64_t errors() const { return errors_; }
    /// The last failed read as one line ("ALSA device 'NAME': read failed (reason)"); empty if none.
    [[nodiscard]] std::string lastErrorText() const;

private:
    using Clock = std::chrono::steady_clock;
    [[nodiscard]] hal::Status fail(int alsaError);
    [[nodiscard]] hal::Status restart(hal::AudioRead& out);
    void downmix(const std::int16_t* frames, int count, std::int16_t* mono) const;

    _snd_pcm* pcm_ = nullptr;
    AlsaCaptureConfig config_;
    int periodFrames_ = 0;
    int bufferFrames_ = 0;
    std::vector<std::int16_t> interleaved_;  // one ALSA buffer of frames, sized by open()
    // The missing-sample estimate (see restart()): the last time the device buffer was known to
    // be empty, and the samples delivered since then.
    Clock::time_point drainedAt_{};
    std::int64_t deliveredSinceDrained_ = 0;
    std::uint64_t overruns_ = 0;
    std::uint64_t missingSamples_ = 0;
    std::uint64_t errors_ = 0;
    int lastError_ = 0;  // negative errno of the last failed read, 0 if none
};

}  // namespace hal::host
