// SPDX-License-Identifier: MIT
// libsndfile and raw-PCM readers behind AudioInput.
#include "hal/host/audio_input.hpp"

#include <sndfile.h>
#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace hal::host {

namespace {

constexpr int kMaxChannels = 64;            // for files as for raw PCM: a microphone array, not a fuzzed header
constexpr std::size_t kChunkFrames = 4096;  // frames read per library call: bounds every buffer here

/// libsndfile's own name of a (masked) format code, asked with `command`, or `fallback`.
std::string formatInfoName(int masked, int command, const std::string& fallback) {
    SF_FORMAT_INFO fi{};
    fi.format = masked;
    if (sf_command(nullptr, command, &fi, sizeof fi) == 0 && fi.name != nullptr) {
        return fi.name;
    }
    return fallback;
}

std::string subtypeName(int format) {
    switch (format & SF_FORMAT_SUBMASK) {
        case SF_FORMAT_PCM_S8: return "PCM 8-bit signed";
        case SF_FORMAT_PCM_U8: return "PCM 8-bit";
        case SF_FORMAT_PCM_16: return "PCM 16-bit";
        case SF_FORMAT_PCM_24: return "PCM 24-bit";
        case SF_FORMAT_PCM_32: return "PCM 32-bit";
        case SF_FORMAT_FLOAT: return "float32";
        case SF_FORMAT_DOUBLE: return "float64";
        default:
            return formatInfoName(format & SF_FORMAT_SUBMASK, SFC_GET_FORMAT_INFO,
                                  "subtype 0x" + std::to_string(format & SF_FORMAT_SUBMASK));
    }
}

std::string majorName(int format) {
    switch (format & SF_FORMAT_TYPEMASK) {
        case SF_FORMAT_WAV: return "WAV";
        case SF_FORMAT_WAVEX: return "WAV (extensible)";
        case SF_FORMAT_RF64: return "RF64";
        case SF_FORMAT_AIFF: return "AIFF";
        case SF_FORMAT_FLAC: return "FLAC";
        default: return formatInfoName(format & SF_FORMAT_TYPEMASK, SFC_GET_FORMAT_MAJOR, "format");
    }
}

std::uint32_t le32(const unsigned char* p) {
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// For RIFF/WAVE files: the declared size of the data chunk versus the bytes present. Returns an
// empty string when consistent (or not a RIFF file), else the reason.
std::string checkRiffTruncation(const std::string& path, long long fileBytes) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) {
        return {};
    }
    std::array<unsigned char, 12> head{};
    std::string reason;
    if (std::fread(head.data(), 1, head.size(), f) == head.size() && std::memcmp(head.data(), "RIFF", 4) == 0 &&
        std::memcmp(head.data() + 8, "WAVE", 4) == 0) {
        long long pos = 12;
        for (int guard = 0; guard < 256; ++guard) {
            std::array<unsigned char, 8> chunk{};
            if (std::fseek(f, static_cast<long>(pos), SEEK_SET) != 0 ||
                std::fread(chunk.data(), 1, chunk.size(), f) != chunk.size()) {
                reason = "truncated: no data chunk before the end of the file";
                break;
            }
            const std::uint32_t size = le32(chunk.data() + 4);
            if (std::memcmp(chunk.data(), "data", 4) == 0) {
                const long long have = fileBytes - pos - 8;
                // 0 and 0xFFFFFFFF are streaming placeholders that libsndfile resolves itself.
                if (size != 0 && size != 0xFFFFFFFFu && static_cast<long long>(size) > have) {
                    reason = "truncated: data chunk declares " + std::to_string(size) + " bytes, file holds " +
                             std::to_string(have < 0 ? 0 : have);
                }
                break;
            }
            pos += 8 + static_cast<long long>(size) + (size & 1u);
            if (pos > fileBytes) {
                reason = "truncated: chunk runs past the end of the file";
                break;
            }
        }
    }
    std::fclose(f);
    return reason;
}

}  // namespace

bool parseRawSampleFormat(const std::string& text, RawSampleFormat& out) {
    struct Name {
        const char* name;
        RawSampleFormat format;
    };
    static const Name kNames[] = {
        {"u8", RawSampleFormat::U8},       {"s16le", RawSampleFormat::S16LE}, {"s16", RawSampleFormat::S16LE},
        {"s24le", RawSampleFormat::S24LE}, {"s24", RawSampleFormat::S24LE},   {"s32le", RawSampleFormat::S32LE},
        {"s32", RawSampleFormat::S32LE},   {"f32le", RawSampleFormat::F32LE}, {"f32", RawSampleFormat::F32LE},
        {"f64le", RawSampleFormat::F64LE}, {"f64", RawSampleFormat::F64LE}};
    for (const auto& n : kNames) {
        if (text == n.name) {
            out = n.format;
            return true;
        }
    }
    return false;
}

int rawSampleBytes(RawSampleFormat format) {
    switch (format) {
        case RawSampleFormat::U8: return 1;
        case RawSampleFormat::S16LE: return 2;
        case RawSampleFormat::S24LE: return 3;
        case RawSampleFormat::S32LE: return 4;
        case RawSampleFormat::F32LE: return 4;
        case RawSampleFormat::F64LE: return 8;
    }
    return 2;
}

struct AudioInput::Impl {
    SNDFILE* file = nullptr;
    std::FILE* raw = nullptr;
    RawSampleFormat rawFormat = RawSampleFormat::S16LE;
    std::string name;
    std::vector<float> interleaved;
    std::vector<unsigned char> bytes;
    std::size_t carry = 0;  // bytes of a partial frame kept from the previous read

    ~Impl() {
        if (file != nullptr) {
            sf_close(file);
        }
    }
};

AudioInput::AudioInput() : impl_(std::make_unique<Impl>()) {}
AudioInput::~AudioInput() = default;

bool AudioInput::openFile(const std::string& path) {
    impl_ = std::make_unique<Impl>();
    decimation_ = 1;
    phase_ = 0;
    impl_->name = path;
    error_.clear();
    warning_.clear();
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        error_ = path + ": cannot open: " + std::strerror(errno);
        return false;
    }
    if (S_ISDIR(st.st_mode)) {
        error_ = path + ": is a directory, not an audio file";
        return false;
    }
    if (st.st_size == 0) {
        error_ = path + ": file is empty";
        return false;
    }
    SF_INFO sfInfo{};
    impl_->file = sf_open(path.c_str(), SFM_READ, &sfInfo);
    if (impl_->file == nullptr) {
        const std::string why = sf_strerror(nullptr);
        error_ = path + ": unsupported or corrupt audio file (libsndfile: " + why + ")";
        return false;
    }
    const std::string truncated = checkRiffTruncation(path, static_cast<long long>(st.st_size));
    if (!truncated.empty()) {
        error_ = path + ": " + truncated;
        return false;
    }
    if (sfInfo.channels < 1 || sfInfo.channels > kMaxChannels || sfInfo.samplerate <= 0) {
        error_ = path + ": unsupported: " + std::to_string(sfInfo.channels) + " channels at " +
                 std::to_string(sfInfo.samplerate) + " Hz (1.." + std::to_string(kMaxChannels) + " channels)";
        return false;
    }
    if (sfInfo.frames <= 0) {
        error_ = path + ": contains no audio frames";
        return false;
    }
    info_.sampleRateHz = sfInfo.samplerate;
    info_.channels = sfInfo.channels;
    info_.frames = sfInfo.frames;
    info_.format = majorName(sfInfo.format) + " " + subtypeName(sfInfo.format);
    sourceRateHz_ = info_.sampleRateHz;
    return true;
}

bool AudioInput::openRaw(std::FILE* stream, const std::string& name, RawSampleFormat format, int sampleRateHz,
                         int channels) {
    impl_ = std::make_unique<Impl>();
    decimation_ = 1;
    phase_ = 0;
    impl_->name = name;
    error_.clear();
    warning_.clear();
    if (stream == nullptr) {
        error_ = name + ": cannot read the stream";
        return false;
    }
    if (sampleRateHz <= 0 || channels < 1 || channels > kMaxChannels) {
        error_ = name + ": raw PCM needs a positive --rate and 1..64 --channels";
        return false;
    }
    impl_->raw = stream;
    impl_->rawFormat = format;
    info_.sampleRateHz = sampleRateHz;
    info_.channels = channels;
    info_.frames = -1;
    static const char* kNames[] = {"u8", "s16le", "s24le", "s32le", "f32le", "f64le"};
    info_.format = std::string("raw ") + kNames[static_cast<int>(format)];
    sourceRateHz_ = sampleRateHz;
    return true;
}

namespace {
double decodeRaw(const unsigned char* p, RawSampleFormat format) {
    switch (format) {
        case RawSampleFormat::U8: return (static_cast<double>(p[0]) - 128.0) / 128.0;
        case RawSampleFormat::S16LE: {
            const auto v = static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
            return static_cast<double>(v) / 32768.0;
        }
        case RawSampleFormat::S24LE: {
            std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                              (static_cast<std::uint32_t>(p[2]) << 16);
            if ((u & 0x800000u) != 0) {
                u |= 0xFF000000u;
            }
            return static_cast<double>(static_cast<std::int32_t>(u)) / 8388608.0;
        }
        case RawSampleFormat::S32LE: return static_cast<double>(static_cast<std::int32_t>(le32(p))) / 2147483648.0;
        case RawSampleFormat::F32LE: {
            const std::uint32_t u = le32(p);
            float f = 0.0f;
            std::memcpy(&f, &u, sizeof f);
            return static_cast<double>(f);
        }
        case RawSampleFormat::F64LE: {
            const std::uint64_t u =
                static_cast<std::uint64_t>(le32(p)) | (static_cast<std::uint64_t>(le32(p + 4)) << 32);
            double d = 0.0;
            std::memcpy(&d, &u, sizeof d);
            return d;
        }
    }
    return 0.0;
}
}  // namespace

int AudioInput::decimateToAtMost(int maxRateHz) {
    if (maxRateHz <= 0 || info_.sampleRateHz <= maxRateHz) {
        return info_.sampleRateHz;
    }
    const int k = (info_.sampleRateHz + maxRateHz - 1) / maxRateHz;
    decimation_ = k;
    // Windowed-sinc (Blackman) low-pass, cutoff 0.45 of the output rate, unity DC gain.
    const int n = 24 * k + 1;
    const double fc = 0.45 / k;  // cycles per input sample
    taps_.assign(static_cast<std::size_t>(n), 0.0f);
    std::vector<double> h(static_cast<std::size_t>(n));
    double sum = 0.0;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < n; ++i) {
        const double m = i - (n - 1) / 2.0;
        const double sinc = m == 0.0 ? 2.0 * fc : std::sin(2.0 * pi * fc * m) / (pi * m);
        const double w = 0.42 - 0.5 * std::cos(2.0 * pi * i / (n - 1)) + 0.08 * std::cos(4.0 * pi * i / (n - 1));
        h[static_cast<std::size_t>(i)] = sinc * w;
        sum += sinc * w;
    }
    for (int i = 0; i < n; ++i) {
        taps_[static_cast<std::size_t>(i)] = static_cast<float>(h[static_cast<std::size_t>(i)] / sum);
    }
    history_.assign(static_cast<std::size_t>(n - 1), 0.0f);
    info_.sampleRateHz = info_.sampleRateHz / k;
    if (info_.frames > 0) {
        info_.frames = (info_.frames + k - 1) / k;
    }
    return info_.sampleRateHz;
}

int AudioInput::read(float* out, int maxFrames) {
    if (decimation_ <= 1) {
        return readSource(out, maxFrames);
    }
    if (out == nullptr || maxFrames <= 0 || !error_.empty()) {
        return 0;
    }
    const std::size_t k = static_cast<std::size_t>(decimation_);
    // Source samples are read and filtered in bounded chunks: maxFrames * k can be large (a
    // fuzzed header claimed a rate that asked for 2.9 GB here).
    const std::size_t taps = taps_.size();
    std::vector<float>& hist = history_;
    int produced = 0;
    while (produced < maxFrames) {
        const std::size_t left = static_cast<std::size_t>(maxFrames - produced) * k;
        const int want = static_cast<int>(left < kChunkFrames ? left : kChunkFrames);
        block_.resize(static_cast<std::size_t>(want));
        const int got = readSource(block_.data(), want);
        if (got <= 0) {
            break;
        }
        // Output sample j is the causal filter over the source samples up to j*k. A window of
        // (maxFrames - produced) * k samples holds at most maxFrames - produced output phases.
        for (std::size_t i = 0; i < static_cast<std::size_t>(got); ++i) {
            hist.push_back(block_[i]);
            if (phase_ % k == 0) {
                double acc = 0.0;
                const std::size_t base = hist.size() - taps;
                for (std::size_t t = 0; t < taps; ++t) {
                    acc += static_cast<double>(taps_[t]) * static_cast<double>(hist[base + t]);
                }
                out[produced++] = static_cast<float>(acc);
            }
            ++phase_;
        }
        // Keep only the last taps - 1 samples.
        if (hist.size() > taps - 1) {
            hist.erase(hist.begin(), hist.end() - static_cast<std::ptrdiff_t>(taps - 1));
        }
    }
    return produced;
}

int AudioInput::readSource(float* out, int maxFrames) {
    if (out == nullptr || maxFrames <= 0 || !error_.empty()) {
        return 0;
    }
    const int ch = info_.channels;
    if (impl_->file != nullptr) {
        // In bounded chunks, so the interleaved buffer never exceeds kChunkFrames frames.
        int total = 0;
        while (total < maxFrames) {
            const int left = maxFrames - total;
            const int want = left < static_cast<int>(kChunkFrames) ? left : static_cast<int>(kChunkFrames);
            impl_->interleaved.resize(static_cast<std::size_t>(want) * static_cast<std::size_t>(ch));
            const sf_count_t got = sf_readf_float(impl_->file, impl_->interleaved.data(), want);
            if (got < 0) {
                error_ = impl_->name + ": read error (libsndfile: " + sf_strerror(impl_->file) + ")";
                return 0;
            }
            for (sf_count_t i = 0; i < got; ++i) {
                double sum = 0.0;
                for (int c = 0; c < ch; ++c) {
                    sum += static_cast<double>(impl_->interleaved[static_cast<std::size_t>(i * ch + c)]);
                }
                out[total + i] = static_cast<float>(sum / ch);
            }
            total += static_cast<int>(got);
            if (got < want) {
                break;  // end of file
            }
        }
        return total;
    }
    if (impl_->raw == nullptr) {
        return 0;
    }
    const std::size_t frameBytes =
        static_cast<std::size_t>(rawSampleBytes(impl_->rawFormat)) * static_cast<std::size_t>(ch);
    // At most kChunkFrames frames per call (a stream returns what it has anyway).
    const std::size_t frameLimit =
        static_cast<std::size_t>(maxFrames) < kChunkFrames ? static_cast<std::size_t>(maxFrames) : kChunkFrames;
    const std::size_t want = frameBytes * frameLimit;
    impl_->bytes.resize(want);
    std::size_t have = impl_->carry;
    // Read until at least one whole frame or the end of the stream.
    while (have < frameBytes) {
        const std::size_t got = std::fread(impl_->bytes.data() + have, 1, want - have, impl_->raw);
        if (got == 0) {
            if (std::ferror(impl_->raw) != 0) {
                error_ = impl_->name + ": read error: " + std::strerror(errno);
                return 0;
            }
            if (have > 0) {
                warning_ = impl_->name + ": ignored a partial trailing frame of " + std::to_string(have) + " bytes";
            }
            impl_->carry = 0;
            return 0;
        }
        have += got;
    }
    const std::size_t frames = have / frameBytes;
    const int bytesPerSample = rawSampleBytes(impl_->rawFormat);
    for (std::size_t i = 0; i < frames; ++i) {
        double sum = 0.0;
        for (int c = 0; c < ch; ++c) {
            sum += decodeRaw(impl_->bytes.data() + i * frameBytes + static_cast<std::size_t>(c * bytesPerSample),
                             impl_->rawFormat);
        }
        out[i] = static_cast<float>(sum / ch);
    }
    impl_->carry = have - frames * frameBytes;
    if (impl_->carry > 0) {
        std::memmove(impl_->bytes.data(), impl_->bytes.data() + frames * frameBytes, impl_->carry);
    }
    return static_cast<int>(frames);
}

std::int64_t samplesDueAtTick(std::int64_t tick, int rateHz, int tickHz) {
    if (tick <= 0 || rateHz <= 0 || tickHz <= 0) {
        return 0;
    }
    // tick * rate may exceed int64 only after ~10^10 s of audio; fine.
    return tick * static_cast<std::int64_t>(rateHz) / static_cast<std::int64_t>(tickHz);
}

}  // namespace hal::host
