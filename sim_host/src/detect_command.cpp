// SPDX-License-Identifier: MIT
// earshot-sim detect FILE [--detector paper|robust|energy] [--csv OUT]: runs a jackhammer detector
// over an audio file (or raw PCM on stdin with FILE = -) and writes one CSV row per hop.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "hal/host/audio_input.hpp"
#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/commands.hpp"

namespace sim {

namespace {

namespace audio = earshot::audio;

struct DetectOptions {
    std::string input;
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

// Streams the audio through the detector in tick-aligned frames, one CSV row per hop.
template <class Detector>
bool runDetector(Detector& det, hal::host::AudioInput& in, int tickHz, std::FILE* csv, Summary& sum,
                 std::uint64_t& faults) {
    const double rate = static_cast<double>(det.sampleRateHz());
    std::fprintf(csv, "time_s,state,snr_db,periodicity,impulsiveness,score,fault,rms,floor_rms,shape\n");
    auto sink = [&](const audio::HopReport& r) {
        std::fprintf(csv, "%.6f,%u,%.4f,%.4f,%.4f,%.4f,%u,%.6g,%.6g,%.4f\n", static_cast<double>(r.endSample) / rate,
                     static_cast<unsigned>(r.state), static_cast<double>(r.snrDb), static_cast<double>(r.periodicity),
                     static_cast<double>(r.impulsiveness), static_cast<double>(r.score), static_cast<unsigned>(r.fault),
                     static_cast<double>(r.rms), static_cast<double>(r.floorRms), static_cast<double>(r.shape));
        ++sum.hops;
        sum.onHops += r.state;
        if (sum.hops > 1 && r.state != sum.lastState) {
            ++sum.transitions;
        }
        sum.lastState = r.state;
    };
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

}  // namespace

int detectCommand(int argc, char** argv) {
    CLI::App app{"Run a jackhammer detector over an audio file; CSV per hop (time_s,state,cues)", "earshot-sim detect"};
    DetectOptions opt;
    app.add_option("FILE", opt.input, "audio file (WAV, FLAC, ...) or - for raw PCM on stdin")->required();
    app.add_option("--detector", opt.detector, "paper | robust | energy (baseline)")
        ->check(CLI::IsMember({"paper", "robust", "energy"}));
    app.add_option("--csv", opt.csvPath, "write the CSV here (default: standard output)");
    app.add_option("--rate", opt.rawRateHz, "raw PCM (FILE = -): sample rate [Hz]");
    app.add_option("--format", opt.rawFormat, "raw PCM (FILE = -): u8 s16le s24le s32le f32le f64le");
    app.add_option("--channels", opt.rawChannels, "raw PCM (FILE = -): interleaved channels, mixed to mono");
    app.add_option("--tick-hz", opt.tickHz, "frames per second handed to the detector (simulated tick rate)")
        ->check(CLI::Range(1, 48000));
    if (const auto exit = parseCommandLine(app, argc, argv)) {
        return *exit;
    }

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

    std::optional<hal::host::AtomicFile> file;
    std::FILE* csv = stdout;
    if (!opt.csvPath.empty()) {
        file.emplace(opt.csvPath);
        csv = file->stream();
        if (csv == nullptr) {
            std::fprintf(stderr, "earshot-sim detect: %s: cannot write the CSV\n", opt.csvPath.c_str());
            return 1;
        }
    }

    Summary sum;
    std::uint64_t faults = 0;
    bool ok = false;
    if (opt.detector == "paper") {
        audio::DetectorConfig cfg;
        cfg.sampleRateHz = rate;
        audio::PaperDetector det(cfg);
        ok = runDetector(det, in, opt.tickHz, csv, sum, faults);
    } else if (opt.detector == "energy") {
        audio::EnergyConfig cfg;
        cfg.sampleRateHz = rate;
        audio::EnergyDetector det(cfg);
        ok = runDetector(det, in, opt.tickHz, csv, sum, faults);
    } else {
        audio::RobustConfig cfg;
        cfg.sampleRateHz = rate;
        audio::RobustDetector det(cfg);
        ok = runDetector(det, in, opt.tickHz, csv, sum, faults);
    }
    bool writeOk = true;
    if (!file) {
        writeOk = std::fflush(csv) == 0 && std::ferror(csv) == 0;
    } else if (!ok) {
        file->discard();
    } else if (!file->commit()) {
        writeOk = false;
        std::fprintf(stderr, "earshot-sim detect: %s: cannot write the CSV\n", opt.csvPath.c_str());
    }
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
    const double onS = static_cast<double>(sum.onHops) * sum.hopS;
    const double onPct = sum.hops > 0 ? 100.0 * static_cast<double>(sum.onHops) / static_cast<double>(sum.hops) : 0.0;
    std::fprintf(
        stderr,
        "earshot-sim detect: %s: %s detector, %.3f s of audio at %d Hz%s, ON %.3f s (%.1f %%), %llu transitions, "
        "%llu fault hops\n",
        opt.input.c_str(), opt.detector.c_str(), sum.audioS, rate,
        rate != in.sourceRateHz() ? (" (decimated from " + std::to_string(in.sourceRateHz()) + " Hz)").c_str() : "",
        onS, onPct, static_cast<unsigned long long>(sum.transitions), static_cast<unsigned long long>(faults));
    return 0;
}

}  // namespace sim
