// SPDX-License-Identifier: MIT
// Detector benchmark: host time per second of audio for each detector, fed in 10 ms frames (one
// control tick) as the firmware would. Target: <= 0.2 ms per second of 16 kHz audio.
// Prints figures; never fails on timing.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_clock.hpp"
#include "detector_timing.hpp"
#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"

namespace audio = earshot::audio;

namespace {

// Site-like test signal: noise plus 3 s bursts of a 22 Hz blow train every 6 s.
std::vector<float> makeSignal(int rate, double seconds) {
    std::mt19937_64 rng(1);
    std::normal_distribution<float> n01(0.0f, 1.0f);
    std::vector<float> x(static_cast<std::size_t>(seconds * rate));
    const double period = rate / 22.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double t = double(i) / rate;
        float v = 0.05f * n01(rng);
        if (std::fmod(t, 6.0) > 3.0) {
            v += 0.6f * n01(rng) * float(std::exp(-std::fmod(double(i), period) / (0.002 * rate)));
        }
        x[i] = v;
    }
    return x;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot audio detector benchmark: host time per second of audio"};
    double seconds = 120.0;
    int passes = 7;
    std::vector<int> rates{16000, 48000};
    int frameMs = 10;
    app.add_option("--seconds", seconds, "audio length per pass")->check(CLI::PositiveNumber);
    app.add_option("--passes", passes, "timed passes (median reported)")->check(CLI::PositiveNumber);
    app.add_option("--rate", rates, "sample rates to measure")->check(CLI::Range(8000, 48000));
    app.add_option("--frame-ms", frameMs, "samples handed over per call [ms]")->check(CLI::Range(1, 1000));
    CLI11_PARSE(app, argc, argv);

    const int core = bench::pinToCore();
    const bench::TscTimer timer = bench::calibrateTsc();
    std::printf(
        "audio_bench: %s, pinned to core %d, %.0f s of audio per pass, %d passes (median and min), %d ms frames\n",
        bench::machineDescription().c_str(), core, seconds, passes, frameMs);
    std::printf("%-8s %-8s %16s %16s %14s %12s\n", "rate_hz", "detector", "us_per_audio_s", "min_us_per_s",
                "x_real_time", "on_frac");
    for (int rate : rates) {
        const auto x = makeSignal(rate, seconds);
        const auto frame = static_cast<std::size_t>(rate * frameMs / 1000);
        bench::forEachDetector(rate, [&](const char* name, auto detector, const auto& cfg) {
            using Detector = typename decltype(detector)::type;
            const auto r = bench::timeDetectorPasses<Detector>(cfg, x, rate, passes, frame, timer);
            std::printf("%-8d %-8s %16.1f %16.1f %14.0f %12.3f\n", rate, name, r.nsPerAudioSecond / 1000.0,
                        r.minNsPerAudioSecond / 1000.0, 1e9 / r.nsPerAudioSecond, r.onFraction);
        });
    }
    std::printf("target: <= 200 us per second of 16 kHz audio (>= 5000x real time)\n");
    return 0;
}
