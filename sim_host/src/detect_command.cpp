// SPDX-License-Identifier: MIT
// earshot-sim detect FILE [--detector paper|robust|energy] [--csv OUT]: runs a jackhammer detector
// over an audio file (or raw PCM on stdin with FILE = -, or a live ALSA capture device with
// --alsa DEVICE instead of FILE) and writes one CSV row per hop.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "hal/host/audio_input.hpp"
#if defined(EARSHOT_HAVE_ALSA)
#include "hal/host/alsa_capture.hpp"
#endif
#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/commands.hpp"

namespace sim {

namespace {

namespace audio = earshot::audio;

struct DetectOptions {
    std::string input;
    std::string alsaDevice;
    double seconds = 10.0;  // --alsa: capture duration
    std::string detector = "robust";
    std::string csvPath;
    int rawRateHz = 16000;
    std::string rawFormat = "s16le";
    int rawChannels = 1;
    int tickHz = 100;  // frames handed to the detector per call: one control tick of audio
};

struct Summary {
    std::uint64_t hops = 0;
    std::uint64_t onHops = 0;
    std::uint64_t transitions = 0;
    std::uint8_t lastState = 0;
    double hopS = 0.0;
    double audioS = 0.0;
};

// Writes the CSV header, then one row per hop (hop reports go to operator()), and keeps the summary.
class HopCsv {
public:
    HopCsv(std::FILE* csv, int rateHz, Summary& sum) : csv_(csv), rate_(static_cast<double>(rateHz)), sum_(sum) {
        std::fprintf(csv_, "time_s,state,snr_db,periodicity,impulsiveness,score,fault,rms,floor_rms,shape\n");
    }
    void operator()(const audio::HopReport& r) {
        std::fprintf(csv_, "%.6f,%u,%.4f,%.4f,%.4f,%.4f,%u,%.6g,%.6g,%.4f\n", static_cast<double>(r.endSample) / rate_,
                     static_cast<unsigned>(r.state), static_cast<double>(r.snrDb), static_cast<double>(r.periodicity),
                     static_cast<double>(r.impulsiveness), static_cast<double>(r.score), static_cast<unsigned>(r.fault),
                     static_cast<double>(r.rms), static_cast<double>(r.floorRms), static_cast<double>(r.shape));
        ++sum_.hops;
        sum_.onHops += r.state;
        if (sum_.hops > 1 && r.state != sum_.lastState) {
            ++sum_.transitions;
        }
        sum_.lastState = r.state;
    }

private:
    std::FILE* csv_;
    double rate_;
    Summary& sum_;
};

// Streams the audio through the detector in tick-aligned frames, one CSV row per hop.
template <class Detector>
bool runDetector(Detector& det, hal::host::AudioInput& in, int tickHz, std::FILE* csv, Summary& sum,
                 std::uint64_t& faults) {
    const double rate = static_cast<double>(det.sampleRateHz());
    HopCsv sink(csv, det.sampleRateHz(), sum);
    std::vector<float> frame;
    std::int64_t consumed = 0;
    for (std::int64_t tick = 1;; ++tick) {
        const std::int64_t due = hal::host::samplesDueAtTick(tick, det.sampleRateHz(), tickHz);
        const int want = static_cast<int>(due - consumed);
        if (want <= 0) {
            continue;
        }
        frame.resize(static_cast<std::size_t>(want));
        int got = 0;
        while (got < want) {
            const int n = in.read(frame.data() + got, want - got);
            if (n <= 0) {
                break;
            }
            got += n;
        }
        if (got > 0) {
            det.process(frame.data(), got, sink);
            consumed += got;
        }
        if (!in.ok()) {
            return false;
        }
        if (got < want) {
            break;
        }
    }
    faults = det.faultCount();
    sum.hopS = static_cast<double>(det.hopSamples()) / rate;
    sum.audioS = static_cast<double>(consumed) / rate;
    return true;
}

#if defined(EARSHOT_HAVE_ALSA)
// A live stream that delivers nothing (no samples, no overrun) for this long has stalled.
constexpr std::chrono::seconds kCaptureStallTimeout{2};
// Wait between polls that found nothing (the capture is read without blocking).
constexpr std::chrono::milliseconds kCapturePollInterval{5};

// Streams a live capture through the detector until `seconds` of audio have passed (samples
// heard plus samples lost), one CSV row per hop. Samples lost to an overrun go to the detector as
// missing: time advances and the hops they fall in are fault hops. False with `error` set if the
// device fails or stalls.
template <class Detector>
bool runLiveDetector(Detector& det, hal::host::AlsaCapture& capture, double seconds, int tickHz, std::FILE* csv,
                     Summary& sum, std::uint64_t& faults, std::string& error) {
    const int rateHz = det.sampleRateHz();
    const double rate = static_cast<double>(rateHz);
    HopCsv sink(csv, rateHz, sum);
    const auto target = static_cast<std::int64_t>(std::llround(seconds * rate));
    const int chunk = rateHz / tickHz > 0 ? rateHz / tickHz : 1;
    std::vector<std::int16_t> frame(static_cast<std::size_t>(chunk));
    std::int64_t passed = 0;  // samples heard + samples missing
    std::int64_t heard = 0;
    auto lastAudio = std::chrono::steady_clock::now();
    while (passed < target) {
        const int want = static_cast<int>(target - passed < chunk ? target - passed : chunk);
        hal::AudioRead got{};
        if (capture.read(frame.data(), want, got) == hal::Status::Error) {
            error = capture.lastErrorText();
            return false;
        }
        if (got.missingSamples > 0) {
            const auto missing =
                static_cast<int>(target - passed < got.missingSamples ? target - passed : got.missingSamples);
            det.noteMissing(missing, sink);
            passed += missing;
        }
        if (got.samples > 0) {
            det.process(frame.data(), got.samples, sink);
            passed += got.samples;
            heard += got.samples;
        }
        const auto now = std::chrono::steady_clock::now();
        if (got.samples > 0 || got.missingSamples > 0) {
            lastAudio = now;
        } else if (now - lastAudio > kCaptureStallTimeout) {
            error = "ALSA device '" + capture.config().device + "': no audio for " +
                    std::to_string(kCaptureStallTimeout.count()) + " s (the capture stalled)";
            return false;
        } else {
            std::this_thread::sleep_for(kCapturePollInterval);
        }
    }
    faults = det.faultCount();
    sum.hopS = static_cast<double>(det.hopSamples()) / rate;
    sum.audioS = static_cast<double>(heard) / rate;
    return true;
}
#endif

/// Runs run(detector) with the detector named (paper, energy, robust) set up for rateHz.
template <class Run>
bool withDetector(const std::string& name, int rateHz, Run&& run) {
    if (name == "paper") {
        audio::DetectorConfig cfg;
        cfg.sampleRateHz = rateHz;
        audio::PaperDetector det(cfg);
        return run(det);
    }
    if (name == "energy") {
        audio::EnergyConfig cfg;
        cfg.sampleRateHz = rateHz;
        audio::EnergyDetector det(cfg);
        return run(det);
    }
    audio::RobustConfig cfg = name == "robust-v1" ? audio::RobustConfig::v1() : audio::RobustConfig{};
    cfg.sampleRateHz = rateHz;
    audio::RobustDetector det(cfg);
    return run(det);
}

/// Where the CSV goes: standard output, or OUT through an AtomicFile (nothing half-written).
class CsvOutput {
public:
    /// False (after the error line) if OUT cannot be written.
    [[nodiscard]] bool open(const std::string& path) {
        path_ = path;
        if (path.empty()) {
            return true;
        }
        file_.emplace(path);
        stream_ = file_->stream();
        if (stream_ == nullptr) {
            std::fprintf(stderr, "earshot-sim detect: %s: cannot write the CSV\n", path.c_str());
            return false;
        }
        return true;
    }
    [[nodiscard]] std::FILE* stream() const { return stream_; }
    /// After the run: the file is committed if the run succeeded, else removed. False if the
    /// CSV could not be written (the error line printed for a file).
    [[nodiscard]] bool finish(bool runOk) {
        if (!file_) {
            return std::fflush(stream_) == 0 && std::ferror(stream_) == 0;
        }
        if (!runOk) {
            file_->discard();
            return true;
        }
        if (!file_->commit()) {
            std::fprintf(stderr, "earshot-sim detect: %s: cannot write the CSV\n", path_.c_str());
            return false;
        }
        return true;
    }

private:
    std::string path_;
    std::optional<hal::host::AtomicFile> file_;
    std::FILE* stream_ = stdout;
};

/// The summary line's common part: "DETECTOR detector, S s of audio at R Hz[extra], ON ..., N
/// transitions, F fault hops".
void printSummary(const char* source, const DetectOptions& opt, const Summary& sum, int rateHz,
                  const std::string& rateNote, std::uint64_t faults, const std::string& extra) {
    const double onS = static_cast<double>(sum.onHops) * sum.hopS;
    const double onPct = sum.hops > 0 ? 100.0 * static_cast<double>(sum.onHops) / static_cast<double>(sum.hops) : 0.0;
    std::fprintf(stderr,
                 "earshot-sim detect: %s: %s detector, %.3f s of audio at %d Hz%s, ON %.3f s (%.1f %%), %llu "
                 "transitions, %llu fault hops%s\n",
                 source, opt.detector.c_str(), sum.audioS, rateHz, rateNote.c_str(), onS, onPct,
                 static_cast<unsigned long long>(sum.transitions), static_cast<unsigned long long>(faults),
                 extra.c_str());
}

int detectFile(const DetectOptions& opt) {
    hal::host::AudioInput in;
    if (opt.input == "-") {
        hal::host::RawSampleFormat format{};
        if (!hal::host::parseRawSampleFormat(opt.rawFormat, format)) {
            std::fprintf(stderr, "earshot-sim detect: --format '%s' is not one of u8 s16le s24le s32le f32le f64le\n",
                         opt.rawFormat.c_str());
            return 2;
        }
        if (!in.openRaw(stdin, "<stdin>", format, opt.rawRateHz, opt.rawChannels)) {
            std::fprintf(stderr, "earshot-sim detect: %s\n", in.error().c_str());
            return 2;
        }
    } else if (!in.openFile(opt.input)) {
        std::fprintf(stderr, "earshot-sim detect: %s\n", in.error().c_str());
        return 1;
    }
    // Faster sources (88.2/96/192 kHz) are low-passed and decimated to <= 48 kHz on the host.
    const int rate = in.decimateToAtMost(audio::kMaxSampleRateHz);
    if (rate < audio::kMinSampleRateHz || rate > audio::kMaxSampleRateHz) {
        std::fprintf(stderr, "earshot-sim detect: %s: unsupported sample rate %d Hz (the detectors take %d-%d Hz)\n",
                     opt.input.c_str(), rate, audio::kMinSampleRateHz, audio::kMaxSampleRateHz);  // only < 8 kHz now
        return 1;
    }

    CsvOutput out;
    if (!out.open(opt.csvPath)) {
        return 1;
    }
    Summary sum;
    std::uint64_t faults = 0;
    const bool ok = withDetector(
        opt.detector, rate, [&](auto& det) { return runDetector(det, in, opt.tickHz, out.stream(), sum, faults); });
    const bool writeOk = out.finish(ok);
    if (!ok) {
        std::fprintf(stderr, "earshot-sim detect: %s\n", in.error().c_str());
        return 1;
    }
    if (!writeOk) {
        return 1;
    }
    if (!in.warning().empty()) {
        std::fprintf(stderr, "earshot-sim detect: warning: %s\n", in.warning().c_str());
    }
    printSummary(opt.input.c_str(), opt, sum, rate,
                 rate != in.sourceRateHz() ? " (decimated from " + std::to_string(in.sourceRateHz()) + " Hz)" : "",
                 faults, "");
    return 0;
}

int detectLive(const DetectOptions& opt) {
#if defined(EARSHOT_HAVE_ALSA)
    if (opt.rawRateHz < audio::kMinSampleRateHz || opt.rawRateHz > audio::kMaxSampleRateHz) {
        std::fprintf(stderr, "earshot-sim detect: --rate %d Hz: the detectors take %d-%d Hz\n", opt.rawRateHz,
                     audio::kMinSampleRateHz, audio::kMaxSampleRateHz);
        return 2;
    }
    hal::host::AlsaCaptureConfig config;
    config.device = opt.alsaDevice;
    config.rateHz = opt.rawRateHz;
    config.channels = opt.rawChannels;
    hal::host::AlsaCapture capture;
    std::string error;
    if (!capture.open(config, error)) {
        std::fprintf(stderr, "earshot-sim detect: %s\n", error.c_str());
        return 1;
    }

    CsvOutput out;
    if (!out.open(opt.csvPath)) {
        return 1;
    }
    Summary sum;
    std::uint64_t faults = 0;
    const bool ok = withDetector(opt.detector, config.rateHz, [&](auto& det) {
        return runLiveDetector(det, capture, opt.seconds, opt.tickHz, out.stream(), sum, faults, error);
    });
    capture.close();
    const bool writeOk = out.finish(ok);
    if (!ok) {
        std::fprintf(stderr, "earshot-sim detect: %s\n", error.c_str());
        return 1;
    }
    if (!writeOk) {
        return 1;
    }
    const std::string source = "ALSA device '" + opt.alsaDevice + "'";
    const std::string losses = ", " + std::to_string(capture.overruns()) + " overruns (" +
                               std::to_string(capture.missingSamples()) + " samples missing)";
    printSummary(source.c_str(), opt, sum, config.rateHz, "", faults, losses);
    return 0;
#else
    (void)opt;
    std::fprintf(stderr, "earshot-sim detect: --alsa: this earshot-sim was built without ALSA (libasound2-dev)\n");
    return 2;
#endif
}

}  // namespace

int detectCommand(int argc, char** argv) {
    CLI::App app{"Run a jackhammer detector over an audio file or a live ALSA capture; CSV per hop (time_s,state,cues)",
                 "earshot-sim detect"};
    DetectOptions opt;
    app.add_option("FILE", opt.input, "audio file (WAV, FLAC, ...) or - for raw PCM on stdin (or --alsa)");
    CLI::Option* alsa =
        app.add_option("--alsa", opt.alsaDevice, "capture live from this ALSA device (default, hw:1,0, ...), not FILE");
    app.add_option("--seconds", opt.seconds, "--alsa: how long to capture [s] (default 10)")->needs(alsa);
    app.add_option("--detector", opt.detector,
                   "paper | robust | robust-v1 (robust, reduced configuration) | energy (baseline)")
        ->check(CLI::IsMember({"paper", "robust", "robust-v1", "energy"}));
    app.add_option("--csv", opt.csvPath, "write the CSV here (default: standard output)");
    app.add_option("--rate", opt.rawRateHz, "raw PCM (FILE = -) or --alsa: sample rate [Hz]");
    app.add_option("--format", opt.rawFormat, "raw PCM (FILE = -): u8 s16le s24le s32le f32le f64le");
    app.add_option("--channels", opt.rawChannels,
                   "raw PCM (FILE = -) or --alsa: interleaved channels, averaged to mono");
    app.add_option("--tick-hz", opt.tickHz, "frames per second handed to the detector (simulated tick rate)")
        ->check(CLI::Range(1, 48000));
    if (const auto exit = parseCommandLine(app, argc, argv)) {
        return *exit;
    }
    const bool live = alsa->count() > 0;
    const bool file = app.count("FILE") > 0;
    if (live == file) {
        return commandFailure(app.get_name(), live ? "give FILE or --alsa DEVICE, not both"
                                                   : "give an audio FILE (- for raw PCM on stdin) or --alsa DEVICE");
    }
    constexpr double kMaxCaptureS = 1e7;  // 115 days: keeps the sample count far from overflow
    if (live && !(opt.seconds > 0.0 && opt.seconds <= kMaxCaptureS)) {  // NaN fails too
        return commandFailure(app.get_name(), "--seconds must be more than 0 and at most 1e7");
    }
    return live ? detectLive(opt) : detectFile(opt);
}

}  // namespace sim
