// SPDX-License-Identifier: MIT
// Bearing estimator benchmark: host time per second of multichannel int16 audio, fed in 10 ms
// frames as the firmware would, for the default 4-mic config and a few variants. Prints
// figures; never fails on timing (the target's figure is counted under QEMU).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_clock.hpp"
#include "earshot/audio/bearing_estimator.hpp"

namespace audio = earshot::audio;

namespace {

// A 22 Hz train of decaying clicks from 60 degrees over noise, each microphone delayed by its
// far-field delay rounded to whole samples (the cost does not depend on the exact delays).
std::vector<std::int16_t> makeSignal(const audio::BearingConfig& cfg, double seconds) {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n01(0.0, 1.0);
    const int rate = cfg.sampleRateHz;
    const auto frames = static_cast<std::size_t>(seconds * rate);
    std::vector<double> source(frames);
    const double period = rate / 22.0;
    for (std::size_t i = 0; i < frames; ++i) {
        source[i] = 0.6 * n01(rng) * std::exp(-std::fmod(double(i), period) / (0.002 * rate));
    }
    const double theta = 60.0 * 3.141592653589793 / 180.0;
    std::vector<std::int16_t> x(frames * static_cast<std::size_t>(cfg.micCount));
    for (int c = 0; c < cfg.micCount; ++c) {
        const auto& m = cfg.mics[static_cast<std::size_t>(c)];
        const double delay =
            -(double(m.xM) * std::cos(theta) + double(m.yM) * std::sin(theta)) / double(cfg.speedOfSoundMps) * rate;
        const auto shift = static_cast<long>(std::lround(delay)) + 64;
        for (std::size_t i = 0; i < frames; ++i) {
            const long j = static_cast<long>(i) - shift;
            const double v = (j >= 0 ? source[static_cast<std::size_t>(j)] : 0.0) + 0.05 * n01(rng);
            x[i * static_cast<std::size_t>(cfg.micCount) + static_cast<std::size_t>(c)] =
                static_cast<std::int16_t>(std::clamp(v * 8000.0, -32768.0, 32767.0));
        }
    }
    return x;
}

struct Result {
    double medianNsPerS = 0.0;
    double minNsPerS = 0.0;
    double bearingDeg = 0.0;
    double confidence = 0.0;
    std::uint32_t updates = 0;
};

Result timePasses(const audio::BearingConfig& cfg, const std::vector<std::int16_t>& x, int passes, int frameMs,
                  const bench::TscTimer& timer) {
    const int mics = cfg.micCount;
    const auto frames = static_cast<int>(x.size() / static_cast<std::size_t>(mics));
    const int chunk = cfg.sampleRateHz * frameMs / 1000;
    std::vector<double> perPass;
    Result r;
    for (int p = 0; p < passes; ++p) {
        audio::BearingEstimator est(cfg);
        const auto t0 = bench::ticksBegin();
        for (int i = 0; i < frames; i += chunk) {
            est.process(x.data() + static_cast<std::ptrdiff_t>(i) * mics, std::min(chunk, frames - i), mics);
        }
        const auto t1 = bench::ticksEnd();
        perPass.push_back(timer.spanNs(t0, t1));
        r.bearingDeg = double(est.estimate().bearingRad) * 180.0 / 3.141592653589793;
        r.confidence = double(est.estimate().confidence);
        r.updates = est.estimate().updates;
    }
    std::sort(perPass.begin(), perPass.end());
    const double seconds = static_cast<double>(frames) / cfg.sampleRateHz;
    r.medianNsPerS = perPass[perPass.size() / 2] / seconds;
    r.minNsPerS = perPass.front() / seconds;
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot bearing estimator benchmark: host time per second of multichannel audio"};
    double seconds = 60.0;
    int passes = 7;
    int frameMs = 10;
    app.add_option("--seconds", seconds, "audio length per pass")->check(CLI::PositiveNumber);
    app.add_option("--passes", passes, "timed passes (median reported)")->check(CLI::PositiveNumber);
    app.add_option("--frame-ms", frameMs, "samples handed over per call [ms]")->check(CLI::Range(1, 1000));
    CLI11_PARSE(app, argc, argv);

    const int core = bench::pinToCore();
    const bench::TscTimer timer = bench::calibrateTsc();
    std::printf(
        "doa_bench: %s, pinned to core %d, %.0f s of audio per pass, %d passes (median and min), %d ms frames\n",
        bench::machineDescription().c_str(), core, seconds, passes, frameMs);
    std::printf("%-34s %14s %12s %9s %8s %10s\n", "config", "ns_per_audio_s", "min_ns_per_s", "updates", "conf",
                "bearing");
    struct Variant {
        const char* name;
        audio::BearingConfig cfg;
    };
    std::vector<Variant> variants;
    variants.push_back({"4 mics 16 kHz fft 512 128 ms", audio::BearingConfig{}});
    {
        audio::BearingConfig c;
        c.fftSize = 1024;
        variants.push_back({"4 mics 16 kHz fft 1024 128 ms", c});
    }
    {
        audio::BearingConfig c;
        c.updateIntervalMs = 64.0f;
        variants.push_back({"4 mics 16 kHz fft 512 64 ms", c});
    }
    {
        audio::BearingConfig c;
        c.micCount = 3;
        variants.push_back({"3 mics 16 kHz fft 512 128 ms", c});
    }
    {
        audio::BearingConfig c;
        c.micCount = 2;
        variants.push_back({"2 mics 16 kHz fft 512 128 ms", c});
    }
    {
        audio::BearingConfig c;
        c.sampleRateHz = 48000;
        c.frameSamples = 1024;
        c.fftSize = 1024;
        variants.push_back({"4 mics 48 kHz fft 1024 128 ms", c});
    }
    for (const Variant& v : variants) {
        const auto x = makeSignal(v.cfg, seconds);
        const Result r = timePasses(v.cfg, x, passes, frameMs, timer);
        std::printf("%-34s %14.0f %12.0f %9u %8.3f %10.1f\n", v.name, r.medianNsPerS, r.minNsPerS, r.updates,
                    r.confidence, r.bearingDeg);
    }
    std::printf("source at 60.0 deg (delays rounded to whole samples: the bearing is a sanity check only)\n");
    return 0;
}
