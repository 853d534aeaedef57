// SPDX-License-Identifier: MIT
// Host audio input: every supported WAV format written at test time with libsndfile and read
// back, bad files (missing, empty, truncated, unsupported), raw PCM streams, tick alignment.
#include <doctest/doctest.h>
#include <sndfile.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/host/audio_input.hpp"
#include "hal/host/timed_audio_source.hpp"

using hal::host::AudioInput;

namespace {
/// The run's scratch folder, removed with everything in it when the test program exits: a test
/// leaves nothing behind.
class ScratchDir {
public:
    ScratchDir() {
        char pattern[] = "/tmp/earshot_audio_test_XXXXXX";
        if (const char* d = ::mkdtemp(pattern)) {
            path_ = d;
        }
    }
    ~ScratchDir() {
        if (!path_.empty()) {
            std::error_code ignored;
            std::filesystem::remove_all(path_, ignored);
        }
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    [[nodiscard]] const std::string& path() const { return path_; }

private:
    std::string path_;
};

std::string tempDir() {
    static ScratchDir dir;
    REQUIRE(!dir.path().empty());
    return dir.path();
}

double sourceSample(int i, int ch, int rate) {
    const double s = 0.5 * std::sin(2.0 * 3.141592653589793 * 440.0 * i / rate);
    return ch == 0 ? s : -0.25 * s + 0.1;
}

std::string writeFile(const std::string& name, int format, int rate, int channels, int frames) {
    const std::string path = tempDir() + "/" + name;
    SF_INFO info{};
    info.samplerate = rate;
    info.channels = channels;
    info.format = format;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    REQUIRE_MESSAGE(f != nullptr, sf_strerror(nullptr));
    std::vector<double> buf(static_cast<std::size_t>(frames * channels));
    for (int i = 0; i < frames; ++i) {
        for (int c = 0; c < channels; ++c) {
            buf[static_cast<std::size_t>(i * channels + c)] = sourceSample(i, c, rate);
        }
    }
    REQUIRE(sf_writef_double(f, buf.data(), frames) == frames);
    sf_close(f);
    return path;
}

std::vector<float> readAll(AudioInput& in) {
    std::vector<float> out;
    std::vector<float> block(1000);
    for (;;) {
        const int n = in.read(block.data(), 1000);
        if (n <= 0) {
            break;
        }
        out.insert(out.end(), block.begin(), block.begin() + n);
    }
    return out;
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
}

std::string readBytes(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    REQUIRE(f != nullptr);
    std::string s;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
        s.append(buf, n);
    }
    std::fclose(f);
    return s;
}

void checkOneLineError(const AudioInput& in, const std::string& path, const std::string& reason) {
    CHECK_FALSE(in.ok());
    INFO("error: " << in.error());
    CHECK(in.error().find(path) != std::string::npos);
    CHECK(in.error().find(reason) != std::string::npos);
    CHECK(in.error().find('\n') == std::string::npos);
}
}  // namespace

TEST_CASE("Every WAV format reads back as the written signal, mixed to mono") {
    struct Case {
        const char* name;
        int format;
        int rate;
        int channels;
        double tolerance;
        const char* formatName;
    };
    const Case cases[] = {
        {"u8.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_U8, 8000, 1, 1.0 / 64, "PCM 8-bit"},
        {"s16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 2.0 / 32768, "PCM 16-bit"},
        {"s24.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 44100, 1, 2.0 / 8388608, "PCM 24-bit"},
        {"s32.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_32, 48000, 1, 1e-7, "PCM 32-bit"},
        {"f32.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 22050, 1, 1e-7, "float32"},
        {"f64.wav", SF_FORMAT_WAV | SF_FORMAT_DOUBLE, 16000, 1, 1e-7, "float64"},
        {"stereo16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 2, 2.0 / 32768, "PCM 16-bit"},
        {"extensible.wav", SF_FORMAT_WAVEX | SF_FORMAT_PCM_16, 48000, 2, 2.0 / 32768, "extensible"},
        {"extensible24.wav", SF_FORMAT_WAVEX | SF_FORMAT_PCM_24, 96000, 1, 2.0 / 8388608, "extensible"},
    };
    for (const Case& c : cases) {
        const int frames = c.rate / 2 + 17;
        const std::string path = writeFile(c.name, c.format, c.rate, c.channels, frames);
        AudioInput in;
        INFO(c.name << ": " << in.error());
        REQUIRE(in.openFile(path));
        CHECK(in.info().sampleRateHz == c.rate);
        CHECK(in.info().channels == c.channels);
        CHECK(in.info().frames == frames);
        CHECK(in.info().format.find(c.formatName) != std::string::npos);
        const auto x = readAll(in);
        REQUIRE(in.ok());
        REQUIRE(x.size() == static_cast<std::size_t>(frames));
        double worst = 0.0;
        for (int i = 0; i < frames; ++i) {
            double expect = 0.0;
            for (int ch = 0; ch < c.channels; ++ch) {
                expect += sourceSample(i, ch, c.rate);
            }
            expect /= c.channels;
            worst = std::max(worst, std::fabs(static_cast<double>(x[static_cast<std::size_t>(i)]) - expect));
        }
        CHECK(worst <= c.tolerance);
    }
}

TEST_CASE("A float WAV passes NaN through to the detector (which counts it)") {
    const std::string path = tempDir() + "/nan.wav";
    SF_INFO info{};
    info.samplerate = 16000;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    REQUIRE(f != nullptr);
    float data[4] = {0.1f, NAN, -0.2f, 0.0f};
    REQUIRE(sf_writef_float(f, data, 4) == 4);
    sf_close(f);
    AudioInput in;
    REQUIRE(in.openFile(path));
    float out[4] = {};
    REQUIRE(in.read(out, 4) == 4);
    CHECK(std::isnan(out[1]));
    CHECK(out[2] == doctest::Approx(-0.2));
}

TEST_CASE("Bad files: one-line error naming the file and the reason") {
    const std::string dir = tempDir();
    {
        AudioInput in;
        const std::string path = dir + "/does-not-exist.wav";
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "No such file");
    }
    {
        const std::string path = dir + "/empty.wav";
        writeBytes(path, "");
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "empty");
    }
    {
        const std::string full = writeFile("full.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 16000);
        const std::string bytes = readBytes(full);
        const std::string path = dir + "/truncated.wav";
        writeBytes(path, bytes.substr(0, bytes.size() / 2));
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "truncated");
        const std::string headerOnly = dir + "/truncated-header.wav";
        writeBytes(headerOnly, bytes.substr(0, 30));
        AudioInput in2;
        CHECK_FALSE(in2.openFile(headerOnly));
        CHECK(in2.error().find(headerOnly) != std::string::npos);
        CHECK(in2.error().find('\n') == std::string::npos);
    }
    {
        // Found by fuzz_audio_file: a header claiming hundreds of channels (and a rate to
        // decimate from) made a read allocate 2.9 GB. Files are held to 1..64 channels.
        const std::string path = writeFile("many-channels.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 65, 10);
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "65 channels");
        const std::string ok = writeFile("sixty-four.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 64, 10);
        AudioInput in64;
        CHECK(in64.openFile(ok));
    }
    {
        const std::string path = dir + "/not-audio.wav";
        writeBytes(path, "this is a text file, not a RIFF WAVE file\n");
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "unsupported");
    }
    {
        // A RIFF WAVE whose fmt chunk names an unknown codec (format tag 0x1234).
        std::string wav = readBytes(writeFile("codec.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 100));
        const std::size_t fmt = wav.find("fmt ");
        REQUIRE(fmt != std::string::npos);
        wav[fmt + 8] = 0x34;
        wav[fmt + 9] = 0x12;
        const std::string path = dir + "/unknown-codec.wav";
        writeBytes(path, wav);
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "unsupported");
    }
    {
        const std::string path = writeFile("zero-frames.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 0);
        AudioInput in;
        CHECK_FALSE(in.openFile(path));
        checkOneLineError(in, path, "no audio");
    }
    {
        AudioInput in;
        CHECK_FALSE(in.openFile(dir));
        checkOneLineError(in, dir, "directory");
    }
}

TEST_CASE("Raw PCM streams: every sample format, channels mixed, partial trailing frame noted") {
    struct Case {
        const char* name;
        int bytes;
    };
    for (const Case c :
         {Case{"u8", 1}, Case{"s16le", 2}, Case{"s24le", 3}, Case{"s32le", 4}, Case{"f32le", 4}, Case{"f64le", 8}}) {
        hal::host::RawSampleFormat fmt{};
        REQUIRE(hal::host::parseRawSampleFormat(c.name, fmt));
        CHECK(hal::host::rawSampleBytes(fmt) == c.bytes);
        std::FILE* f = std::tmpfile();
        REQUIRE(f != nullptr);
        // Two channels: +v and +v/2 -> mono 0.75 v, for v in a ramp.
        const int frames = 1000;
        for (int i = 0; i < frames; ++i) {
            const double v = (i % 200 - 100) / 128.0;
            for (int ch = 0; ch < 2; ++ch) {
                const double s = ch == 0 ? v : 0.5 * v;
                unsigned char b[8] = {};
                if (c.bytes == 1) {
                    b[0] = static_cast<unsigned char>(std::lround(s * 128.0 + 128.0));
                } else if (std::string(c.name) == "f32le") {
                    const float fl = static_cast<float>(s);
                    std::memcpy(b, &fl, 4);
                } else if (std::string(c.name) == "f64le") {
                    std::memcpy(b, &s, 8);
                } else {
                    const long long scale = 1LL << (8 * c.bytes - 1);
                    const long long q = std::llround(s * static_cast<double>(scale));
                    for (int k = 0; k < c.bytes; ++k) {
                        b[k] = static_cast<unsigned char>((static_cast<unsigned long long>(q) >> (8 * k)) & 0xFF);
                    }
                }
                std::fwrite(b, 1, static_cast<std::size_t>(c.bytes), f);
            }
        }
        std::fputc(0x7F, f);  // a stray byte: partial frame
        std::rewind(f);
        AudioInput in;
        REQUIRE(in.openRaw(f, "<stdin>", fmt, 16000, 2));
        const auto x = readAll(in);
        std::fclose(f);
        INFO(c.name);
        REQUIRE(in.ok());
        REQUIRE(x.size() == static_cast<std::size_t>(frames));
        double worst = 0.0;
        for (int i = 0; i < frames; ++i) {
            const double v = (i % 200 - 100) / 128.0;
            worst = std::max(worst, std::fabs(static_cast<double>(x[static_cast<std::size_t>(i)]) - 0.75 * v));
        }
        CHECK(worst < 1.0 / 128.0);
        CHECK(in.warning().find("partial") != std::string::npos);
    }
    hal::host::RawSampleFormat fmt{};
    CHECK_FALSE(hal::host::parseRawSampleFormat("mp3", fmt));
}

TEST_CASE("Frames aligned to simulated time: drift-free sample counts per tick") {
    // 44.1 kHz at a 300 Hz tick is 147 samples per tick; at 7 Hz it is 6300; 16 kHz at 300 Hz is 53.33.
    CHECK(hal::host::samplesDueAtTick(300, 16000, 300) == 16000);
    CHECK(hal::host::samplesDueAtTick(1, 16000, 300) == 53);
    CHECK(hal::host::samplesDueAtTick(2, 16000, 300) == 106);
    CHECK(hal::host::samplesDueAtTick(3, 16000, 300) == 160);
    std::int64_t total = 0;
    for (std::int64_t k = 1; k <= 3000; ++k) {
        total += hal::host::samplesDueAtTick(k, 44100, 100) - hal::host::samplesDueAtTick(k - 1, 44100, 100);
    }
    CHECK(total == 44100 * 30);

    const std::string path = writeFile("timed.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 16000);
    AudioInput in;
    REQUIRE(in.openFile(path));
    hal::host::TimedAudioSource src(in);
    CHECK(src.sampleRateHz() == 16000);
    std::vector<std::int16_t> buf(20000);
    hal::AudioRead got;
    src.advanceTo(0.25);
    REQUIRE(src.read(buf.data(), 20000, got) == hal::Status::Ok);
    CHECK(got.samples == 4000);
    REQUIRE(src.read(buf.data(), 20000, got) == hal::Status::Ok);
    CHECK(got.samples == 0);     // nothing new until time advances
    src.advanceToTick(31, 100);  // 0.31 s
    REQUIRE(src.read(buf.data(), 100, got) == hal::Status::Ok);
    CHECK(got.samples == 100);  // capacity-limited
    REQUIRE(src.read(buf.data(), 20000, got) == hal::Status::Ok);
    CHECK(got.samples == 4960 - 4000 - 100);
    src.advanceTo(5.0);
    REQUIRE(src.read(buf.data(), 20000, got) == hal::Status::Ok);
    CHECK(got.samples == 16000 - 4960);
    CHECK(src.finished());
}

TEST_CASE("Sources above 48 kHz are low-passed and decimated: in-band kept, out-of-band removed") {
    const std::string dir = tempDir();
    for (int rate : {96000, 192000, 88200}) {
        for (double f : {1000.0, 30000.0}) {
            if (f >= rate / 2.0) {
                continue;
            }
            const std::string path = dir + "/dec" + std::to_string(rate) + "_" + std::to_string(int(f)) + ".wav";
            SF_INFO info{};
            info.samplerate = rate;
            info.channels = 1;
            info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
            SNDFILE* sf = sf_open(path.c_str(), SFM_WRITE, &info);
            REQUIRE(sf != nullptr);
            std::vector<float> x(static_cast<std::size_t>(rate));
            for (std::size_t i = 0; i < x.size(); ++i) {
                x[i] = static_cast<float>(0.5 * std::sin(2.0 * 3.141592653589793 * f * double(i) / rate));
            }
            REQUIRE(sf_writef_float(sf, x.data(), rate) == rate);
            sf_close(sf);
            AudioInput in;
            REQUIRE(in.openFile(path));
            const int outRate = in.decimateToAtMost(48000);
            CHECK(outRate == rate / ((rate + 47999) / 48000));
            CHECK(in.sourceRateHz() == rate);
            const auto y = readAll(in);
            CHECK(y.size() == static_cast<std::size_t>(in.info().frames));
            double p = 0.0;
            for (std::size_t i = y.size() / 4; i < y.size(); ++i) {
                p += double(y[i]) * double(y[i]);
            }
            const double rms = std::sqrt(p / double(y.size() - y.size() / 4));
            INFO(rate << " Hz source, " << f << " Hz tone: rms " << rms);
            if (f < 20000.0) {
                CHECK(rms == doctest::Approx(0.5 / std::sqrt(2.0)).epsilon(0.01));
            } else {
                CHECK(rms < 0.5 / std::sqrt(2.0) * 0.01);  // >= 40 dB down
            }
        }
    }
}

TEST_CASE("Reads give the same samples whatever the block size (bounded internal chunks)") {
    // The reader works in chunks of at most a few thousand frames; a caller's block size, large
    // or small, with or without decimation, must not change a single sample.
    const std::string dir = tempDir();
    const std::string path = writeFile("chunks.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 96000, 3, 50000);
    for (const bool decimate : {false, true}) {
        AudioInput big;
        REQUIRE(big.openFile(path));
        AudioInput small;
        REQUIRE(small.openFile(path));
        if (decimate) {
            REQUIRE(big.decimateToAtMost(16000) == 16000);
            REQUIRE(small.decimateToAtMost(16000) == 16000);
        }
        std::vector<float> all(60000);
        const int n = big.read(all.data(), static_cast<int>(all.size()));
        all.resize(static_cast<std::size_t>(n));
        std::vector<float> pieces;
        std::vector<float> block(7);
        for (int got = small.read(block.data(), 7); got > 0; got = small.read(block.data(), 7)) {
            pieces.insert(pieces.end(), block.begin(), block.begin() + got);
        }
        INFO("decimate " << decimate);
        CHECK(n == (decimate ? (50000 + 5) / 6 : 50000));
        REQUIRE(pieces.size() == all.size());
        CHECK(std::equal(all.begin(), all.end(), pieces.begin()));
    }
}
