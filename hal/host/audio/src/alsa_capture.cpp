// SPDX-License-Identifier: MIT
#include "hal/host/alsa_capture.hpp"

#include <alsa/asoundlib.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <memory>
#include <mutex>

namespace hal::host {

namespace {

constexpr int kMinRateHz = 8000;
constexpr int kMaxRateHz = 192000;
constexpr int kMaxChannels = 8;

// alsa-lib prints its own diagnostics on stderr ("ALSA lib pcm.c:...: Unknown PCM ..."), several
// lines for one failure; the reason reaches the caller through the error codes instead.
void ignoreAlsaMessage(const char* /*file*/, int /*line*/, const char* /*function*/, int /*err*/, const char* /*fmt*/,
                       ...) {}

void silenceAlsaMessages() {
    static std::once_flag once;
    std::call_once(once, [] { snd_lib_error_set_handler(ignoreAlsaMessage); });
}

struct HwParamsFree {
    void operator()(snd_pcm_hw_params_t* p) const { snd_pcm_hw_params_free(p); }
};

std::string deviceError(const std::string& device, const std::string& what) {
    return "ALSA device '" + device + "': " + what;
}

std::string reason(int alsaError) { return std::string(" (") + snd_strerror(alsaError) + ")"; }

std::string range(unsigned lo, unsigned hi) {
    return lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
}

/// The first configuration error, or empty.
std::string checkConfig(const AlsaCaptureConfig& c) {
    if (c.device.empty()) {
        return "no device name given";
    }
    if (c.rateHz < kMinRateHz || c.rateHz > kMaxRateHz) {
        return "rate " + std::to_string(c.rateHz) + " Hz out of range (" + std::to_string(kMinRateHz) + "-" +
               std::to_string(kMaxRateHz) + " Hz)";
    }
    if (c.channels < 1 || c.channels > kMaxChannels) {
        return std::to_string(c.channels) + " channels out of range (1-" + std::to_string(kMaxChannels) + ")";
    }
    if (c.channel < -1 || c.channel >= c.channels) {
        return "channel " + std::to_string(c.channel) + " out of range for " + std::to_string(c.channels) +
               " channels (-1 averages them, 0-" + std::to_string(c.channels - 1) + " takes one)";
    }
    if (c.periodFrames < 1 || c.periodFrames > 1 << 20) {
        return "period of " + std::to_string(c.periodFrames) + " frames out of range (1-1048576)";
    }
    if (c.bufferPeriods < 2 || c.bufferPeriods > 1024) {
        return "buffer of " + std::to_string(c.bufferPeriods) + " periods out of range (2-1024)";
    }
    return {};
}

/// Sets up hw params on an open PCM: interleaved S16_LE, the channels and the exact rate, then the
/// period and buffer sizes (nearest the device allows). Empty on success, else what failed.
std::string configure(snd_pcm_t* pcm, const AlsaCaptureConfig& c, int& periodFrames, int& bufferFrames) {
    snd_pcm_hw_params_t* raw = nullptr;
    if (const int err = snd_pcm_hw_params_malloc(&raw); err < 0) {
        return "cannot allocate its parameters" + reason(err);
    }
    const std::unique_ptr<snd_pcm_hw_params_t, HwParamsFree> hw(raw);
    if (const int err = snd_pcm_hw_params_any(pcm, hw.get()); err < 0) {
        return "cannot query its parameters" + reason(err);
    }
    if (const int err = snd_pcm_hw_params_set_access(pcm, hw.get(), SND_PCM_ACCESS_RW_INTERLEAVED); err < 0) {
        return "no interleaved read access" + reason(err);
    }
    if (const int err = snd_pcm_hw_params_set_format(pcm, hw.get(), SND_PCM_FORMAT_S16_LE); err < 0) {
        return "no 16-bit little-endian samples (S16_LE)" + reason(err);
    }
    // A failed set leaves the parameter space as it was, so the offered range can be reported.
    const auto channels = static_cast<unsigned>(c.channels);
    if (snd_pcm_hw_params_set_channels(pcm, hw.get(), channels) < 0) {
        unsigned lo = 0;
        unsigned hi = 0;
        if (snd_pcm_hw_params_get_channels_min(hw.get(), &lo) < 0 ||
            snd_pcm_hw_params_get_channels_max(hw.get(), &hi) < 0) {
            return std::to_string(c.channels) + " channels not offered";
        }
        return range(lo, hi) + " channels offered, " + std::to_string(c.channels) + " asked";
    }
    const auto rate = static_cast<unsigned>(c.rateHz);
    if (snd_pcm_hw_params_set_rate(pcm, hw.get(), rate, 0) < 0) {
        unsigned nearest = rate;
        int dir = 0;
        if (snd_pcm_hw_params_set_rate_near(pcm, hw.get(), &nearest, &dir) < 0) {
            return "no sample rate offered, " + std::to_string(c.rateHz) + " Hz asked";
        }
        return std::to_string(nearest) + " Hz offered, " + std::to_string(c.rateHz) + " Hz asked";
    }
    auto period = static_cast<snd_pcm_uframes_t>(c.periodFrames);
    int dir = 0;
    if (const int err = snd_pcm_hw_params_set_period_size_near(pcm, hw.get(), &period, &dir); err < 0) {
        return "cannot set a period of " + std::to_string(c.periodFrames) + " frames" + reason(err);
    }
    auto buffer = static_cast<snd_pcm_uframes_t>(period * static_cast<snd_pcm_uframes_t>(c.bufferPeriods));
    if (const int err = snd_pcm_hw_params_set_buffer_size_near(pcm, hw.get(), &buffer); err < 0) {
        return "cannot set a buffer of " + std::to_string(buffer) + " frames" + reason(err);
    }
    if (const int err = snd_pcm_hw_params(pcm, hw.get()); err < 0) {
        return "cannot apply the hardware parameters" + reason(err);
    }
    snd_pcm_uframes_t gotPeriod = 0;
    snd_pcm_uframes_t gotBuffer = 0;
    if (snd_pcm_hw_params_get_period_size(hw.get(), &gotPeriod, &dir) < 0 ||
        snd_pcm_hw_params_get_buffer_size(hw.get(), &gotBuffer) < 0 || gotBuffer == 0 || gotBuffer > INT_MAX) {
        return "no usable period and buffer size";
    }
    periodFrames = static_cast<int>(gotPeriod);
    bufferFrames = static_cast<int>(gotBuffer);
    return {};
}

}  // namespace

AlsaCapture::~AlsaCapture() { close(); }

void AlsaCapture::close() {
    if (pcm_ != nullptr) {
        snd_pcm_close(pcm_);
        pcm_ = nullptr;
    }
}

bool AlsaCapture::open(const AlsaCaptureConfig& config, std::string& error) {
    close();
    if (const std::string bad = checkConfig(config); !bad.empty()) {
        error = deviceError(config.device, bad);
        return false;
    }
    silenceAlsaMessages();
    snd_pcm_t* pcm = nullptr;
    if (const int err = snd_pcm_open(&pcm, config.device.c_str(), SND_PCM_STREAM_CAPTURE, SND_PCM_NONBLOCK); err < 0) {
        error = deviceError(config.device, "cannot open for capture" + reason(err));
        return false;
    }
    int period = 0;
    int buffer = 0;
    std::string bad = configure(pcm, config, period, buffer);
    if (bad.empty()) {
        interleaved_.assign(static_cast<std::size_t>(buffer) * static_cast<std::size_t>(config.channels), 0);
        if (const int err = snd_pcm_start(pcm); err < 0) {
            bad = "cannot start capture" + reason(err);
        }
    }
    if (!bad.empty()) {
        snd_pcm_close(pcm);
        error = deviceError(config.device, bad);
        return false;
    }
    pcm_ = pcm;
    config_ = config;
    periodFrames_ = period;
    bufferFrames_ = buffer;
    drainedAt_ = Clock::now();  // the buffer starts empty
    deliveredSinceDrained_ = 0;
    overruns_ = 0;
    missingSamples_ = 0;
    errors_ = 0;
    lastError_ = 0;
    return true;
}

hal::Status AlsaCapture::read(std::int16_t* buffer, int capacity, hal::AudioRead& out) {
    out = hal::AudioRead{};
    if (pcm_ == nullptr) {
        return fail(-EBADFD);
    }
    if (buffer == nullptr || capacity <= 0) {
        return hal::Status::Ok;
    }
    int n = 0;
    while (n < capacity) {
        const int want = capacity - n < bufferFrames_ ? capacity - n : bufferFrames_;
        const snd_pcm_sframes_t got = snd_pcm_readi(pcm_, interleaved_.data(), static_cast<snd_pcm_uframes_t>(want));
        if (got == -EAGAIN) {
            drainedAt_ = Clock::now();
            deliveredSinceDrained_ = 0;
            break;
        }
        if (got == -EINTR) {
            break;
        }
        if (got < 0) {
            if (n > 0) {
                break;  // deliver what came first; the error is still there on the next read
            }
            if (got == -EPIPE || got == -ESTRPIPE) {
                return restart(out);
            }
            return fail(static_cast<int>(got));
        }
        downmix(interleaved_.data(), static_cast<int>(got), buffer + n);
        n += static_cast<int>(got);
        deliveredSinceDrained_ += got;
        if (got < want) {  // took everything there was
            drainedAt_ = Clock::now();
            deliveredSinceDrained_ = 0;
            break;
        }
    }
    out.samples = n;
    return hal::Status::Ok;
}

// Restarts an overrun (-EPIPE) or suspended (-ESTRPIPE) stream and estimates what it lost. A
// suspended stream is prepared rather than resumed: restarting empties the buffer, so both cases
// share one estimate. The samples lost are all those the device should have captured since the
// buffer was last known empty (drainedAt_: a read that found nothing or took less than it asked),
// minus those delivered since: round((restart time - drainedAt_) * rate) - delivered, on the
// monotonic clock. That counts the full buffer the overrun discarded and the time the stream
// stood still; it is off by the device's period granularity and its clock's deviation from the
// nominal rate over that interval, not more.
hal::Status AlsaCapture::restart(hal::AudioRead& out) {
    int err = snd_pcm_prepare(pcm_);
    if (err == -EAGAIN) {
        return hal::Status::Ok;  // still resuming from a system suspend: try again on the next read
    }
    if (err >= 0) {
        err = snd_pcm_start(pcm_);
    }
    if (err < 0) {
        return fail(err);
    }
    const Clock::time_point now = Clock::now();
    const double dueSamples = std::chrono::duration<double>(now - drainedAt_).count() * config_.rateHz;
    double lost = std::round(dueSamples) - static_cast<double>(deliveredSinceDrained_);
    lost = lost < 0.0 ? 0.0 : (lost > INT_MAX ? INT_MAX : lost);
    drainedAt_ = now;
    deliveredSinceDrained_ = 0;
    out.missingSamples = static_cast<int>(lost);
    ++overruns_;
    missingSamples_ += static_cast<std::uint64_t>(out.missingSamples);
    return hal::Status::Overrun;
}

hal::Status AlsaCapture::fail(int alsaError) {
    lastError_ = alsaError;
    ++errors_;
    return hal::Status::Error;
}

// Mono from interleaved frames: channel k as is, or the mean of all channels rounded to nearest
// with ties away from zero (the mean of int16 values is always an int16 value).
void AlsaCapture::downmix(const std::int16_t* frames, int count, std::int16_t* mono) const {
    const int channels = config_.channels;
    if (config_.channel >= 0 || channels == 1) {
        const int k = config_.channel >= 0 ? config_.channel : 0;
        for (int i = 0; i < count; ++i) {
            mono[i] = frames[i * channels + k];
        }
        return;
    }
    const int half = channels / 2;
    for (int i = 0; i < count; ++i) {
        int sum = 0;
        for (int c = 0; c < channels; ++c) {
            sum += frames[i * channels + c];
        }
        mono[i] = static_cast<std::int16_t>((sum >= 0 ? sum + half : sum - half) / channels);
    }
}

std::string AlsaCapture::lastErrorText() const {
    if (lastError_ == 0) {
        return {};
    }
    if (lastError_ == -EBADFD && pcm_ == nullptr) {
        return deviceError(config_.device, "read while not open");
    }
    return deviceError(config_.device, "read failed" + reason(lastError_));
}

}  // namespace hal::host
