// SPDX-License-Identifier: MIT
// ALSA capture without a sound card. alsa-lib reads a configuration written at test time (the
// ALSA_CONFIG_PATH environment variable names it, and it includes no system or user file), which
// defines two kinds of capture devices:
//   - alsa-lib's own `file` plugin over a `null` slave with an `infile`: capture returns the raw
//     interleaved S16_LE file exactly, as fast as it is read (for exact sample checks);
//   - `earshot_clock` (alsa_clock_pcm.cpp, a test ioplug module): a device that runs in real time
//     and numbers its frames (for non-blocking reads, overruns, suspend, failure, offered rates).
#include <alsa/asoundlib.h>
#include <doctest/doctest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "hal/host/alsa_capture.hpp"

using hal::host::AlsaCapture;
using hal::host::AlsaCaptureConfig;
using Clock = std::chrono::steady_clock;

namespace {

/// The run's scratch folder under the system temp dir, removed with everything in it when the
/// test program exits (whatever failed), and alsa-lib's configuration pointed at a file in it.
class AlsaScratch {
public:
    AlsaScratch() {
        std::string pattern = (std::filesystem::temp_directory_path() / "earshot_alsa_test_XXXXXX").string();
        if (const char* d = ::mkdtemp(pattern.data())) {
            path_ = d;
        }
    }
    ~AlsaScratch() {
        if (configured_) {
            snd_config_update_free_global();
            ::unsetenv("ALSA_CONFIG_PATH");
        }
        if (!path_.empty()) {
            std::error_code ignored;
            std::filesystem::remove_all(path_, ignored);
        }
    }
    AlsaScratch(const AlsaScratch&) = delete;
    AlsaScratch& operator=(const AlsaScratch&) = delete;

    [[nodiscard]] const std::string& path() const { return path_; }
    /// Writes the configuration (once) and makes alsa-lib load it instead of the system's.
    void configure() {
        if (configured_) {
            return;
        }
        const std::string conf = path_ + "/asound.conf";
        std::ofstream out(conf);
        out << "pcm_type.earshot_clock { lib \"" << EARSHOT_ALSA_CLOCK_PLUGIN << "\" }\n";
        for (const char* name : {"mono", "stereo", "three"}) {
            out << "pcm.earshot_file_" << name << " { type file; slave.pcm { type null }; file \"/dev/null\"; infile \""
                << path_ << "/" << name << ".raw\"; format \"raw\" }\n";
        }
        out << "pcm.earshot_clock { type earshot_clock }\n"
            << "pcm.earshot_clock44 { type earshot_clock; rate 44100 }\n"
            << "pcm.earshot_clock2 { type earshot_clock; channels 2 }\n"
            << "pcm.earshot_clock_suspend { type earshot_clock; suspend_at 1600 }\n"
            << "pcm.earshot_clock_fail { type earshot_clock; fail_at 800 }\n";
        out.close();
        REQUIRE(out.good());
        REQUIRE(::setenv("ALSA_CONFIG_PATH", conf.c_str(), 1) == 0);
        snd_config_update_free_global();  // forget any configuration read before
        configured_ = true;
    }

private:
    std::string path_;
    bool configured_ = false;
};

AlsaScratch& scratch() {
    static AlsaScratch dir;
    REQUIRE(!dir.path().empty());
    dir.configure();
    return dir;
}

/// Writes interleaved S16_LE frames as the infile of pcm.earshot_file_NAME.
void writeInfile(const std::string& name, const std::vector<std::int16_t>& samples) {
    std::ofstream out(scratch().path() + "/" + name + ".raw", std::ios::binary);
    out.write(reinterpret_cast<const char*>(samples.data()),
              static_cast<std::streamsize>(samples.size() * sizeof(std::int16_t)));
    REQUIRE(out.good());
}

AlsaCaptureConfig configFor(const std::string& device, int channels = 1, int channel = -1) {
    AlsaCaptureConfig c;
    c.device = device;
    c.channels = channels;
    c.channel = channel;
    return c;
}

void openOrFail(AlsaCapture& capture, const AlsaCaptureConfig& config) {
    std::string error;
    const bool opened = capture.open(config, error);
    REQUIRE_MESSAGE(opened, error);
}

/// Reads `frames` samples in reads of `capacity` (the file devices always have data).
std::vector<std::int16_t> readFrames(AlsaCapture& capture, int frames, int capacity) {
    std::vector<std::int16_t> out;
    std::vector<std::int16_t> block(static_cast<std::size_t>(capacity));
    int reads = 0;
    while (static_cast<int>(out.size()) < frames && ++reads < 100000) {
        const int want =
            frames - static_cast<int>(out.size()) < capacity ? frames - static_cast<int>(out.size()) : capacity;
        hal::AudioRead got{};
        REQUIRE(capture.read(block.data(), want, got) == hal::Status::Ok);
        REQUIRE(got.samples <= want);
        CHECK(got.missingSamples == 0);
        out.insert(out.end(), block.begin(), block.begin() + got.samples);
    }
    return out;
}

/// A ramp over the whole int16 range with both extremes.
std::int16_t ramp(int i) { return static_cast<std::int16_t>((i * 97) % 65536 - 32768); }

/// The documented mono mix: the mean, rounded to nearest with ties away from zero (std::lround).
std::int16_t meanOf(const std::vector<std::int16_t>& frames, int frame, int channels) {
    double sum = 0.0;
    for (int c = 0; c < channels; ++c) {
        sum += frames[static_cast<std::size_t>(frame * channels + c)];
    }
    return static_cast<std::int16_t>(std::lround(sum / channels));
}

/// The clock device's frame number in a sample (mod 32768), and the forward distance b - a.
int forward(std::int16_t a, std::int16_t b) { return ((b - a) % 32768 + 32768) % 32768; }

void requireOneLine(const std::string& error, const std::string& device) {
    CHECK(error.find('\n') == std::string::npos);
    CHECK(error.rfind("ALSA device '" + device + "': ", 0) == 0);
}

}  // namespace

TEST_CASE("ALSA mono capture: an int16 ramp comes out exactly, whatever the read sizes") {
    const int frames = 6000;
    std::vector<std::int16_t> in(frames);
    for (int i = 0; i < frames; ++i) {
        in[static_cast<std::size_t>(i)] = ramp(i);
    }
    in[10] = 32767;
    in[11] = -32768;
    writeInfile("mono", in);
    for (const int capacity : {1, 7, 160, 4096}) {
        CAPTURE(capacity);
        AlsaCapture capture;
        openOrFail(capture, configFor("earshot_file_mono"));
        CHECK(capture.sampleRateHz() == 16000);
        hal::AudioRead none{};
        CHECK(capture.read(nullptr, 10, none) == hal::Status::Ok);
        CHECK(none.samples == 0);
        CHECK(readFrames(capture, frames, capacity) == in);
        CHECK(capture.overruns() == 0);
        CHECK(capture.errors() == 0);
    }
}

TEST_CASE("ALSA stereo capture: the mean rounds to nearest, ties away from zero, and a channel can be taken") {
    std::vector<std::int16_t> in = {1,     2,      -1,     -2,     3,     -4, 5,  -4, 32767,
                                    32767, -32768, -32768, -32768, 32767, 0,  -1, 7,  8};
    const int special = static_cast<int>(in.size()) / 2;
    const int frames = 5000;
    for (int i = special; i < frames; ++i) {
        in.push_back(ramp(i));
        in.push_back(ramp(3 * i + 1));
    }
    writeInfile("stereo", in);
    std::vector<std::int16_t> mean(frames);
    std::vector<std::int16_t> left(frames);
    std::vector<std::int16_t> right(frames);
    for (int i = 0; i < frames; ++i) {
        mean[static_cast<std::size_t>(i)] = meanOf(in, i, 2);
        left[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(2 * i)];
        right[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(2 * i + 1)];
    }
    // The hand-checked ties and extremes: 1.5 -> 2, -1.5 -> -2, -0.5 -> -1, 0.5 -> 1, -0.5 -> -1.
    const std::vector<std::int16_t> expectedHead = {2, -2, -1, 1, 32767, -32768, -1, -1, 8};
    CHECK(std::vector<std::int16_t>(mean.begin(), mean.begin() + special) == expectedHead);

    AlsaCapture averaged;
    openOrFail(averaged, configFor("earshot_file_stereo", 2));
    CHECK(readFrames(averaged, frames, 333) == mean);
    AlsaCapture first;
    openOrFail(first, configFor("earshot_file_stereo", 2, 0));
    CHECK(readFrames(first, frames, 1000) == left);
    AlsaCapture second;
    openOrFail(second, configFor("earshot_file_stereo", 2, 1));
    CHECK(readFrames(second, frames, 1000) == right);
}

TEST_CASE("ALSA three channels: the mean of three (no ties) and each channel") {
    const int frames = 3000;
    std::vector<std::int16_t> in;
    for (int i = 0; i < frames; ++i) {
        in.push_back(ramp(i));
        in.push_back(ramp(5 * i + 2));
        in.push_back(static_cast<std::int16_t>(i % 7 - 3));
    }
    writeInfile("three", in);
    std::vector<std::int16_t> mean(frames);
    for (int i = 0; i < frames; ++i) {
        mean[static_cast<std::size_t>(i)] = meanOf(in, i, 3);
    }
    AlsaCapture averaged;
    openOrFail(averaged, configFor("earshot_file_three", 3));
    CHECK(readFrames(averaged, frames, 512) == mean);
    for (int k = 0; k < 3; ++k) {
        CAPTURE(k);
        std::vector<std::int16_t> channel(frames);
        for (int i = 0; i < frames; ++i) {
            channel[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(3 * i + k)];
        }
        AlsaCapture one;
        openOrFail(one, configFor("earshot_file_three", 3, k));
        CHECK(readFrames(one, frames, 512) == channel);
    }
}

TEST_CASE("ALSA reads never block: a real-time device returns what is there, often nothing, in order") {
    scratch();
    AlsaCapture capture;
    openOrFail(capture, configFor("earshot_clock"));
    CHECK(capture.periodFrames() == 320);
    CHECK(capture.bufferFrames() == 2560);
    std::vector<std::int16_t> block(4096);
    std::vector<std::int16_t> heard;
    int emptyReads = 0;
    auto slowest = Clock::duration::zero();
    const auto start = Clock::now();
    while (Clock::now() - start < std::chrono::milliseconds(200)) {
        hal::AudioRead got{};
        const auto before = Clock::now();
        REQUIRE(capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Ok);
        slowest = std::max(slowest, Clock::now() - before);
        CHECK(got.missingSamples == 0);
        heard.insert(heard.end(), block.begin(), block.begin() + got.samples);
        // Right after a read that drained the device, the next one finds (almost always) nothing
        // and still returns at once.
        hal::AudioRead again{};
        REQUIRE(capture.read(block.data(), static_cast<int>(block.size()), again) == hal::Status::Ok);
        emptyReads += again.samples == 0 ? 1 : 0;
        heard.insert(heard.end(), block.begin(), block.begin() + again.samples);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // A blocking read of 4096 frames would wait 256 ms; these return at once (the bound is loose
    // so that a loaded machine's scheduling does not fail it), mostly empty-handed.
    CHECK(slowest < std::chrono::milliseconds(128));
    CHECK(emptyReads > 0);
    REQUIRE(heard.size() >= 320);  // 200 ms at 16 kHz is 3200 frames; at least one period arrived
    CHECK(heard.size() <= 16 * 400);
    for (std::size_t i = 1; i < heard.size(); ++i) {
        if (forward(heard[i - 1], heard[i]) != 1) {
            FAIL_CHECK("frame " << i << " does not follow frame " << i - 1);
            break;
        }
    }
    CHECK(capture.overruns() == 0);
}

TEST_CASE("ALSA overrun: the stream restarts and the samples lost are reported as missing") {
    scratch();
    AlsaCapture capture;
    openOrFail(capture, configFor("earshot_clock"));
    std::vector<std::int16_t> block(4096);
    hal::AudioRead got{};
    std::int16_t last = 0;
    bool heardAny = false;
    const auto start = Clock::now();
    while (Clock::now() - start < std::chrono::milliseconds(40)) {  // read promptly for a while
        REQUIRE(capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Ok);
        if (got.samples > 0) {
            last = block[static_cast<std::size_t>(got.samples - 1)];
            heardAny = true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    REQUIRE(heardAny);
    // Drain, then stand still for 300 ms: longer than the 160 ms buffer.
    while (capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Ok && got.samples > 0) {
        last = block[static_cast<std::size_t>(got.samples - 1)];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    REQUIRE(capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Overrun);
    CHECK(got.samples == 0);
    const int missing = got.missingSamples;
    CHECK(missing >= capture.bufferFrames());  // the full buffer the restart threw away, at least
    CHECK(missing >= 16 * 300 - 16 * 5);
    CHECK(capture.overruns() == 1);
    CHECK(capture.missingSamples() == static_cast<std::uint64_t>(missing));

    // The stream runs again, and the frames it skipped are the ones reported missing.
    int reads = 0;
    while (++reads < 1000) {
        REQUIRE(capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Ok);
        if (got.samples > 0) {
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(got.samples > 0);
    const int skipped = forward(last, block[0]) - 1;
    CAPTURE(skipped);
    CAPTURE(missing);
    CHECK(std::abs(skipped - missing) <= 160);  // 10 ms of scheduling slack; the gap is ~4800
    CHECK(capture.overruns() == 1);
}

TEST_CASE("ALSA suspend: the stream is restarted like an overrun") {
    scratch();
    AlsaCapture capture;
    openOrFail(capture, configFor("earshot_clock_suspend"));
    std::vector<std::int16_t> block(4096);
    std::vector<std::int16_t> heard;
    int overruns = 0;
    int missing = 0;
    std::size_t gapAt = 0;
    const auto start = Clock::now();
    while (Clock::now() - start < std::chrono::milliseconds(250)) {
        hal::AudioRead got{};
        const hal::Status status = capture.read(block.data(), static_cast<int>(block.size()), got);
        REQUIRE(status != hal::Status::Error);
        if (status == hal::Status::Overrun) {
            ++overruns;
            missing += got.missingSamples;
            gapAt = heard.size();
        }
        heard.insert(heard.end(), block.begin(), block.begin() + got.samples);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    CHECK(overruns == 1);
    CHECK(capture.overruns() == 1);
    REQUIRE(gapAt >= 1600);
    REQUIRE(gapAt < heard.size());
    const int skipped = forward(heard[gapAt - 1], heard[gapAt]) - 1;
    CAPTURE(skipped);
    CAPTURE(missing);
    CHECK(std::abs(skipped - missing) <= 160);
}

TEST_CASE("ALSA device failure: Error, counted, with a one-line reason naming the device") {
    scratch();
    AlsaCapture capture;
    openOrFail(capture, configFor("earshot_clock_fail"));
    std::vector<std::int16_t> block(4096);
    int errors = 0;
    const auto start = Clock::now();
    while (errors < 3 && Clock::now() - start < std::chrono::seconds(2)) {
        hal::AudioRead got{};
        if (capture.read(block.data(), static_cast<int>(block.size()), got) == hal::Status::Error) {
            ++errors;
            CHECK(got.samples == 0);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    CHECK(errors == 3);
    CHECK(capture.errors() == 3);
    CHECK(capture.lastErrorText() == "ALSA device 'earshot_clock_fail': read failed (No such device)");
}

TEST_CASE("ALSA open errors are one line naming the device and what is wrong") {
    scratch();
    struct Case {
        AlsaCaptureConfig config;
        std::string error;
    };
    AlsaCaptureConfig rate44 = configFor("earshot_clock44");
    AlsaCaptureConfig stereoOnly = configFor("earshot_clock2");
    AlsaCaptureConfig lowRate = configFor("earshot_clock");
    lowRate.rateHz = 7999;
    AlsaCaptureConfig highRate = configFor("earshot_clock");
    highRate.rateHz = 192001;
    AlsaCaptureConfig period = configFor("earshot_clock");
    period.periodFrames = 0;
    AlsaCaptureConfig periods = configFor("earshot_clock");
    periods.bufferPeriods = 1;
    const std::vector<Case> cases = {
        {configFor("hw:9"), "ALSA device 'hw:9': cannot open for capture (No such file or directory)"},
        {configFor("no_such_device"),
         "ALSA device 'no_such_device': cannot open for capture (No such file or directory)"},
        {configFor(""), "ALSA device '': no device name given"},
        {rate44, "ALSA device 'earshot_clock44': 44100 Hz offered, 16000 Hz asked"},
        {stereoOnly, "ALSA device 'earshot_clock2': 2 channels offered, 1 asked"},
        {lowRate, "ALSA device 'earshot_clock': rate 7999 Hz out of range (8000-192000 Hz)"},
        {highRate, "ALSA device 'earshot_clock': rate 192001 Hz out of range (8000-192000 Hz)"},
        {configFor("earshot_clock", 0), "ALSA device 'earshot_clock': 0 channels out of range (1-8)"},
        {configFor("earshot_clock", 9), "ALSA device 'earshot_clock': 9 channels out of range (1-8)"},
        {configFor("earshot_clock", 2, 2),
         "ALSA device 'earshot_clock': channel 2 out of range for 2 channels (-1 averages them, 0-1 takes one)"},
        {configFor("earshot_clock", 2, -2),
         "ALSA device 'earshot_clock': channel -2 out of range for 2 channels (-1 averages them, 0-1 takes one)"},
        {period, "ALSA device 'earshot_clock': period of 0 frames out of range (1-1048576)"},
        {periods, "ALSA device 'earshot_clock': buffer of 1 periods out of range (2-1024)"},
    };
    for (const Case& c : cases) {
        CAPTURE(c.error);
        AlsaCapture capture;
        std::string error;
        CHECK_FALSE(capture.open(c.config, error));
        CHECK(error == c.error);
        requireOneLine(error, c.config.device);
        CHECK_FALSE(capture.isOpen());
        CHECK(capture.sampleRateHz() == 0);
    }
}

TEST_CASE("ALSA capture that is not open, or reopened") {
    scratch();
    AlsaCapture capture;
    std::vector<std::int16_t> block(64);
    hal::AudioRead got{};
    CHECK(capture.read(block.data(), 64, got) == hal::Status::Error);
    CHECK(capture.errors() == 1);
    CHECK(capture.lastErrorText() == "ALSA device 'default': read while not open");

    writeInfile("mono", std::vector<std::int16_t>(100, 5));
    openOrFail(capture, configFor("earshot_file_mono"));
    CHECK(capture.errors() == 0);
    CHECK(readFrames(capture, 100, 64) == std::vector<std::int16_t>(100, 5));
    std::string error;
    CHECK_FALSE(capture.open(configFor("earshot_clock44"), error));  // a failed reopen leaves it closed
    CHECK_FALSE(capture.isOpen());
    openOrFail(capture, configFor("earshot_clock"));
    CHECK(capture.isOpen());
    capture.close();
    CHECK(capture.read(block.data(), 64, got) == hal::Status::Error);
}
