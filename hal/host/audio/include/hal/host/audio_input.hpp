// SPDX-License-Identifier: MIT
#pragma once
// Host audio input: any file libsndfile reads (WAV PCM 8/16/24/32, float32/64,
// WAVE_FORMAT_EXTENSIBLE, FLAC, AIFF, ...) at any rate, or raw interleaved PCM from a stream
// (stdin). Channels are averaged to mono; samples come out as float in [-1, 1] (float files pass
// through unchanged, NaN included, so the detector's fault handling sees them).
// Errors are one line naming the file and the reason (error()).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace hal::host {

enum class RawSampleFormat : std::uint8_t { U8, S16LE, S24LE, S32LE, F32LE, F64LE };

/// Parses "u8", "s16le", "s24le", "s32le", "f32le", "f64le" (also "s16", "f32", ...). False if unknown.
[[nodiscard]] bool parseRawSampleFormat(const std::string& text, RawSampleFormat& out);
[[nodiscard]] int rawSampleBytes(RawSampleFormat format);

struct AudioInfo {
    int sampleRateHz = 0;
    int channels = 0;
    std::int64_t frames = -1;  ///< -1 when unknown (a stream)
    std::string format;        ///< e.g. "WAV PCM 16-bit", "raw s16le"
};

class AudioInput {
public:
    AudioInput();
    ~AudioInput();
    AudioInput(const AudioInput&) = delete;
    AudioInput& operator=(const AudioInput&) = delete;

    /// Opens a file. False (and error() set) if it is missing, empty, truncated or unsupported.
    [[nodiscard]] bool openFile(const std::string& path);
    /// Reads raw interleaved little-endian PCM from `stream` (not closed). `name` is used in errors.
    [[nodiscard]] bool openRaw(std::FILE* stream, const std::string& name, RawSampleFormat format, int sampleRateHz,
                               int channels);

    /// Reads up to maxFrames mono samples. Returns the count; 0 at the end (or on error: check ok()).
    int read(float* out, int maxFrames);

    /// For sources faster than maxRateHz: decimate by the smallest integer factor k that brings
    /// the rate to <= maxRateHz (windowed-sinc low-pass at 0.45 of the new rate, then every k-th
    /// sample). Returns the rate read() now delivers (info().sampleRateHz is updated; the
    /// original stays in sourceRateHz()). Call before the first read().
    int decimateToAtMost(int maxRateHz);
    [[nodiscard]] int sourceRateHz() const { return sourceRateHz_; }

    [[nodiscard]] const AudioInfo& info() const { return info_; }
    [[nodiscard]] bool ok() const { return error_.empty(); }
    [[nodiscard]] const std::string& error() const { return error_; }
    /// Non-fatal notes (e.g. a partial trailing sample in a raw stream).
    [[nodiscard]] const std::string& warning() const { return warning_; }

private:
    struct Impl;
    int readSource(float* out, int maxFrames);
    std::unique_ptr<Impl> impl_;
    AudioInfo info_;
    int sourceRateHz_ = 0;
    int decimation_ = 1;
    std::size_t phase_ = 0;  // source samples consumed by the decimator
    std::vector<float> taps_;
    std::vector<float> history_;  // the last taps_.size() - 1 source samples
    std::vector<float> block_;
    std::string error_;
    std::string warning_;
};

/// Sample count due by the end of simulated tick k for a source of rateHz sampled at tickHz
/// ticks per second, without drift: floor(k * rateHz / tickHz) (exact integer arithmetic).
[[nodiscard]] std::int64_t samplesDueAtTick(std::int64_t tick, int rateHz, int tickHz);

}  // namespace hal::host
