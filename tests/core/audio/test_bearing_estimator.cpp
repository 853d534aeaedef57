// SPDX-License-Identifier: MIT
// BearingEstimator: plane waves from random azimuths over 4-, 3- and 2-microphone arrays
// (exact fractional delays from the geometry, in double) against the true azimuth; confidence
// on diffuse noise; invalid input and configs; streaming invariance; no heap.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "doa_signals.hpp"
#include "earshot/audio/bearing_estimator.hpp"
#include "lcg.hpp"

namespace audio = earshot::audio;
using doa_test::kPi;
using doa_test::Source;
using support::Lcg;

namespace {

constexpr double kDeg = 180.0 / kPi;
constexpr std::size_t kSamples = 1u << 15;  // 2.05 s at 16 kHz: 16 estimates

/// About a second of audio (a power of two of samples): 8 estimates at 16 kHz.
std::size_t secondOf(const audio::BearingConfig& cfg) {
    std::size_t n = 1;
    while (n < static_cast<std::size_t>(cfg.sampleRateHz)) n *= 2;
    return n;
}

std::vector<doa_test::Mic> micsOf(const audio::BearingConfig& cfg) {
    std::vector<doa_test::Mic> m;
    for (int i = 0; i < cfg.micCount; ++i) {
        m.push_back({cfg.mics[static_cast<std::size_t>(i)].xM, cfg.mics[static_cast<std::size_t>(i)].yM});
    }
    return m;
}

/// Interleaved frames of a plane wave from thetaRad over the config's array (the first
/// `samples` of a power-of-two record).
std::vector<float> planeWave(const audio::BearingConfig& cfg, double thetaRad, Source source, double snrDb,
                             std::uint64_t seed, std::size_t samples = kSamples) {
    Lcg rng{seed};
    const double rate = cfg.sampleRateHz;
    std::size_t record = 1;
    while (record < samples) record *= 2;
    const auto s = doa_test::makeSource(source, record, rate, rng);
    const auto ch = doa_test::delayed(s, doa_test::planeWaveDelays(micsOf(cfg), thetaRad, rate));
    auto x = doa_test::interleave(ch, snrDb, 0.1, rng);
    x.resize(samples * static_cast<std::size_t>(cfg.micCount));
    return x;
}

/// Independent white noise on every microphone.
std::vector<float> diffuse(int mics, std::uint64_t seed, std::size_t samples = kSamples) {
    Lcg rng{seed};
    std::vector<float> x(samples * static_cast<std::size_t>(mics));
    for (auto& v : x) v = static_cast<float>(0.1 * rng.normal());
    return x;
}

audio::BearingEstimate run(const audio::BearingConfig& cfg, const std::vector<float>& x) {
    audio::BearingEstimator est(cfg);
    est.process(x.data(), static_cast<int>(x.size() / static_cast<std::size_t>(cfg.micCount)), cfg.micCount);
    return est.estimate();
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

struct Errors {
    double median;
    double p90;
    double worst;
};

/// Bearing errors [deg] over `trials` random azimuths (for an ambiguous array, to the nearer of
/// bearing and mirror).
Errors bearingErrors(const audio::BearingConfig& cfg, Source source, double snrDb, int trials, std::uint64_t seed) {
    Lcg pick{seed};
    std::vector<double> err;
    for (int t = 0; t < trials; ++t) {
        const double theta = 2.0 * kPi * pick.uniform() - kPi;
        const auto e =
            run(cfg, planeWave(cfg, theta, source, snrDb, seed * 1000 + static_cast<std::uint64_t>(t), secondOf(cfg)));
        REQUIRE(e.valid);
        double d = doa_test::angleError(e.bearingRad, theta);
        if (e.ambiguous) d = std::min(d, doa_test::angleError(e.mirrorBearingRad, theta));
        err.push_back(d * kDeg);
    }
    return {quantile(err, 0.5), quantile(err, 0.9), quantile(err, 1.0)};
}

audio::BearingConfig triangle() {
    audio::BearingConfig cfg;
    cfg.micCount = 3;
    const float r = 0.1f / std::sqrt(3.0f);  // 10 cm sides
    for (int i = 0; i < 3; ++i) {
        const float a = 2.0f * static_cast<float>(kPi) * static_cast<float>(i) / 3.0f + 0.3f;
        cfg.mics[static_cast<std::size_t>(i)] = {r * std::cos(a), r * std::sin(a)};
    }
    return cfg;
}

audio::BearingConfig pair() {
    audio::BearingConfig cfg;
    cfg.micCount = 2;
    cfg.mics[0] = {0.02f, 0.05f};
    cfg.mics[1] = {0.02f, -0.05f};  // 10 cm along y: the axis points to -y
    return cfg;
}

}  // namespace

TEST_CASE("bearing: 4-mic 10 cm square, random azimuths, white noise and clicks at 10/5/0 dB") {
    // Also with 2x zero padding (fftSize 1024): the same bounds hold, the wrap-around of the
    // unpadded 512-point correlation costs nothing measurable.
    struct Bound {
        double snrDb;
        double median;
        double p90;
    };
    const Bound bounds[] = {{10.0, 0.25, 0.5}, {5.0, 0.35, 0.8}, {0.0, 0.6, 1.5}};
    for (const int fftSize : {512, 1024}) {
        audio::BearingConfig cfg;  // the default array
        cfg.fftSize = fftSize;
        REQUIRE(audio::BearingEstimator(cfg).valid());
        for (const auto source : {Source::WhiteNoise, Source::Clicks}) {
            for (const Bound& b : bounds) {
                if (fftSize == 1024 && b.snrDb != 0.0) continue;
                const Errors e = bearingErrors(cfg, source, b.snrDb, 40, 11 + static_cast<std::uint64_t>(b.snrDb));
                const std::string name = source == Source::WhiteNoise ? "white noise" : "clicks";
                MESSAGE("4 mics, fft " << fftSize << ", " << name << ", " << b.snrDb << " dB: median " << e.median
                                       << " deg, p90 " << e.p90 << " deg, worst " << e.worst << " deg");
                CAPTURE(fftSize);
                CAPTURE(b.snrDb);
                CHECK(e.median < b.median);
                CHECK(e.p90 < b.p90);
            }
        }
    }
}

TEST_CASE("bearing: 3-mic triangle and 48 kHz / 8 kHz, random azimuths at 10 dB") {
    const Errors tri = bearingErrors(triangle(), Source::Clicks, 10.0, 40, 5);
    MESSAGE("3 mics, clicks, 10 dB: median " << tri.median << " deg, p90 " << tri.p90 << " deg");
    CHECK_FALSE(audio::BearingEstimator(triangle()).estimate().ambiguous);
    CHECK(tri.median < 1.5);
    CHECK(tri.p90 < 3.0);
    for (int rate : {8000, 48000}) {
        audio::BearingConfig cfg;
        cfg.sampleRateHz = rate;
        audio::BearingEstimator probe(cfg);
        REQUIRE(probe.valid());
        CAPTURE(rate);
        const Errors e = bearingErrors(cfg, Source::WhiteNoise, 10.0, 30, 6);
        MESSAGE("4 mics at " << rate << " Hz, white noise, 10 dB: median " << e.median << " deg, p90 " << e.p90);
        CHECK(e.median < 1.5);
        CHECK(e.p90 < 3.0);
    }
}

TEST_CASE("bearing: a 2-mic pair is ambiguous, the truth is the bearing or its mirror") {
    const audio::BearingConfig cfg = pair();
    Lcg pick{77};
    std::vector<double> err;
    const double axis = -kPi / 2.0;  // from mic 0 to mic 1
    for (int t = 0; t < 40; ++t) {
        const double theta = 2.0 * kPi * pick.uniform() - kPi;
        const auto e = run(cfg, planeWave(cfg, theta, Source::WhiteNoise, 10.0, 500 + static_cast<std::uint64_t>(t)));
        REQUIRE(e.valid);
        CHECK(e.ambiguous);
        // The mirror about the axis, and the bearing on the counter-clockwise side of it.
        CHECK(doa_test::angleError(e.mirrorBearingRad, 2.0 * axis - e.bearingRad) < 1e-5);
        CHECK(std::sin(e.bearingRad - axis) >= -1e-6);
        const double d =
            std::min(doa_test::angleError(e.bearingRad, theta), doa_test::angleError(e.mirrorBearingRad, theta));
        // Near endfire a pair's delay changes slowly with azimuth: the error is measured away from it.
        if (std::fabs(std::cos(theta - axis)) < 0.9) err.push_back(d * kDeg);
    }
    MESSAGE("2 mics, white noise, 10 dB, 25 deg or more from endfire: median " << quantile(err, 0.5) << " deg, p90 "
                                                                               << quantile(err, 0.9));
    CHECK(quantile(err, 0.5) < 1.5);
    CHECK(quantile(err, 0.9) < 3.0);
    // Three microphones on one line are ambiguous too; a square is not.
    audio::BearingConfig line;
    line.micCount = 3;
    line.mics[0] = {0.0f, 0.0f};
    line.mics[1] = {0.05f, 0.0f};
    line.mics[2] = {0.12f, 0.0f};
    const auto e = run(line, planeWave(line, 2.0, Source::WhiteNoise, 20.0, 9));
    CHECK(e.ambiguous);
    CHECK(std::min(doa_test::angleError(e.bearingRad, 2.0), doa_test::angleError(e.mirrorBearingRad, 2.0)) < 0.03);
    const auto sq = run(audio::BearingConfig{}, planeWave(audio::BearingConfig{}, 2.0, Source::WhiteNoise, 20.0, 9));
    CHECK_FALSE(sq.ambiguous);
    CHECK(sq.mirrorBearingRad == sq.bearingRad);
}

TEST_CASE("frames follow the blows: a click train locked to the update interval is still found") {
    // 15.625 Hz blows, exactly two per 128 ms interval, placed so that the last 512 samples of
    // every interval hold none of them: frames taken at fixed places would see only noise.
    const audio::BearingConfig cfg;
    REQUIRE(audio::BearingEstimator(cfg).hopSamples() == 2048);
    Lcg rng{12};
    std::vector<double> s(kSamples, 0.0);
    for (std::size_t start = 100; start < kSamples; start += 1024) {
        for (std::size_t i = 0; i < 240 && start + i < kSamples; ++i) {
            const double t = static_cast<double>(i);
            s[start + i] = rng.normal() * std::exp(-t / 16.0) + 0.3 * std::exp(-t / 60.0) * std::sin(0.3 * kPi * t);
        }
    }
    Lcg pick{13};
    for (int t = 0; t < 8; ++t) {
        const double theta = 2.0 * kPi * pick.uniform() - kPi;
        const auto ch = doa_test::delayed(s, doa_test::planeWaveDelays(micsOf(cfg), theta, 16000.0));
        const auto x = doa_test::interleave(ch, 10.0, 0.1, rng);
        const auto e = run(cfg, x);
        CAPTURE(theta);
        CHECK(doa_test::angleError(e.bearingRad, theta) * kDeg < 1.0);
        CHECK(e.confidence > 0.8f);
    }
}

TEST_CASE("confidence: diffuse noise stays low, a real source at 10 dB is high") {
    const audio::BearingConfig cfg;
    double diffuseMax = 0.0;  // over every estimate, not only the last
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        audio::BearingEstimator est(cfg);
        const auto x = diffuse(cfg.micCount, seed);
        for (std::size_t i = 0; i < kSamples; i += 512) {
            est.process(x.data() + 4 * i, 512, 4);
            diffuseMax = std::max(diffuseMax, static_cast<double>(est.estimate().confidence));
        }
        REQUIRE(est.estimate().valid);
    }
    double sourceMin = 1.0;
    Lcg pick{3};
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const double theta = 2.0 * kPi * pick.uniform() - kPi;
        const auto source = seed % 2 ? Source::WhiteNoise : Source::Clicks;
        sourceMin =
            std::min(sourceMin, static_cast<double>(run(cfg, planeWave(cfg, theta, source, 10.0, seed)).confidence));
    }
    MESSAGE("confidence: diffuse noise max " << diffuseMax << ", 10 dB source min " << sourceMin);
    CHECK(diffuseMax < 0.2);
    CHECK(sourceMin > 0.8);
    // The source stops, the noise goes on: the confidence falls below the threshold within 2 s
    // (four time constants of the average).
    {
        audio::BearingEstimator est(cfg);
        const auto x = planeWave(cfg, 0.5, Source::Clicks, 10.0, 5);
        est.process(x.data(), static_cast<int>(kSamples), 4);
        REQUIRE(est.estimate().confidence > 0.8f);
        const auto noise = diffuse(cfg.micCount, 99);
        est.process(noise.data(), 32000, 4);
        CHECK(est.estimate().valid);
        CHECK(est.estimate().confidence < 0.2f);
    }
    // Digital silence: valid estimates of confidence 0, nothing non-finite.
    const std::vector<float> silence(kSamples * 4, 0.0f);
    const auto s = run(cfg, silence);
    CHECK(s.valid);
    CHECK(s.confidence == 0.0f);
    CHECK(std::isfinite(s.bearingRad));
}

TEST_CASE("invalid samples: NaN, Inf and absurd values skip their frame, the confidence decays to 0") {
    const audio::BearingConfig cfg;
    const double theta = 0.7;
    const auto x = planeWave(cfg, theta, Source::Clicks, 10.0, 21);
    audio::BearingEstimator est(cfg);
    est.process(x.data(), static_cast<int>(x.size() / 4), 4);
    REQUIRE(est.estimate().confidence > 0.8f);
    const auto good = est.estimate();
    // A bad sample every 256 frames, so in every analysed frame wherever it falls.
    auto bad = x;
    const int hop = est.hopSamples();
    const float poison[] = {NAN, INFINITY, -INFINITY, 1e30f};
    for (std::size_t f = 100; f < bad.size() / 4; f += 256) bad[f * 4 + f % 4] = poison[(f / 256) % 4];
    float last = good.confidence;
    int frames = 0;
    for (int k = 0; k < 30; ++k) {
        const std::size_t start = static_cast<std::size_t>(k % 16) * static_cast<std::size_t>(hop) * 4;
        est.process(bad.data() + start, hop, 4);
        ++frames;
        const auto e = est.estimate();
        CHECK(std::isfinite(e.bearingRad));
        CHECK(std::isfinite(e.confidence));
        CHECK(e.confidence <= last);
        CHECK(e.updates == good.updates);
        if (e.valid) CHECK(e.bearingRad == good.bearingRad);
        last = e.confidence;
    }
    CHECK(est.skippedFrames() == 30u);
    CHECK_FALSE(est.estimate().valid);
    CHECK(est.estimate().confidence == 0.0f);
    // Valid audio again: a new estimate, confident within a few frames.
    est.process(x.data(), static_cast<int>(x.size() / 4), 4);
    CHECK(est.estimate().valid);
    CHECK(est.estimate().confidence > 0.8f);
    CHECK(doa_test::angleError(est.estimate().bearingRad, theta) < 0.05);
}

TEST_CASE("invalid input: missing audio, wrong channel counts and null pointers") {
    const audio::BearingConfig cfg;
    const auto x = planeWave(cfg, -2.0, Source::WhiteNoise, 10.0, 4);
    audio::BearingEstimator est(cfg);
    est.process(x.data(), static_cast<int>(x.size() / 4), 4);
    const auto before = est.estimate();
    // Missing samples inside a frame skip it; outside, they only advance time.
    est.noteMissing(10);
    est.process(x.data(), est.hopSamples() - 10, 4);
    CHECK(est.skippedFrames() == 0u);
    est.noteMissing(est.hopSamples() - 1);
    est.process(x.data(), 1, 4);
    CHECK(est.skippedFrames() == 1u);
    CHECK(est.estimate().updates == before.updates + 1);
    // A wrong channel count is rejected; its frames count as missing.
    est.process(x.data(), est.hopSamples(), 3);
    CHECK(est.rejectedCalls() == 1u);
    CHECK(est.skippedFrames() == 2u);
    // A very long gap forgets the estimate in bounded time.
    est.noteMissing(2000000000);
    CHECK_FALSE(est.estimate().valid);
    CHECK(est.skippedFrames() > 900000u);
    const auto updates = est.estimate().updates;
    est.process(static_cast<const float*>(nullptr), 100, 4);
    est.process(x.data(), -5, 4);
    est.process(x.data(), 0, 4);
    CHECK(est.estimate().updates == updates);
}

TEST_CASE("streaming: any split of the stream, int16 or float, and reset give bit-identical estimates") {
    const audio::BearingConfig cfg;
    const auto x = planeWave(cfg, 1.1, Source::Clicks, 5.0, 8, 3u * 4096u + 777u);
    std::vector<std::int16_t> x16(x.size());
    std::vector<float> xf(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
        x16[i] = static_cast<std::int16_t>(std::lround(std::clamp(x[i] * 32768.0f, -32768.0f, 32767.0f)));
        xf[i] = static_cast<float>(x16[i]) / 32768.0f;
    }
    const int frames = static_cast<int>(x.size() / 4);
    audio::BearingEstimator whole(cfg);
    whole.process(xf.data(), frames, 4);
    const auto ref = whole.estimate();
    REQUIRE(ref.updates >= 6);
    for (int chunk : {1, 7, 160, 2048, 5000}) {
        audio::BearingEstimator est(cfg);
        for (int i = 0; i < frames; i += chunk) est.process(xf.data() + 4 * i, std::min(chunk, frames - i), 4);
        CAPTURE(chunk);
        CHECK(est.estimate().bearingRad == ref.bearingRad);
        CHECK(est.estimate().confidence == ref.confidence);
        CHECK(est.estimate().updates == ref.updates);
    }
    audio::BearingEstimator est16(cfg);
    est16.process(x16.data(), frames, 4);
    CHECK(est16.estimate().bearingRad == ref.bearingRad);
    CHECK(est16.estimate().confidence == ref.confidence);
    whole.reset();
    CHECK_FALSE(whole.estimate().valid);
    CHECK(whole.estimate().updates == 0u);
    whole.process(xf.data(), frames, 4);
    CHECK(whole.estimate().bearingRad == ref.bearingRad);
    CHECK(whole.estimate().confidence == ref.confidence);
}

TEST_CASE("config: out-of-range values are replaced and flagged, an unusable geometry never estimates") {
    const audio::BearingConfig good;
    audio::BearingEstimator reference(good);
    CHECK(reference.valid());
    CHECK(reference.usable());
    CHECK(reference.pairCount() == 6);
    CHECK(reference.hopSamples() == 2048);
    CHECK(reference.fftSize() == 512);
    CHECK(reference.band().firstBin == 16);  // 500 Hz
    CHECK(reference.band().lastBin == 192);  // 6000 Hz
    CHECK(reference.gridSize() == 64);       // 0.65 sample of the diagonal pair's delay per step
    CHECK(reference.pairMicA(5) == 2);
    CHECK(reference.pairMicB(5) == 3);

    auto flagged = [](auto edit) {
        audio::BearingConfig c;
        edit(c);
        audio::BearingEstimator e(c);
        return !e.valid() && e.usable();
    };
    CHECK(flagged([](audio::BearingConfig& c) { c.sampleRateHz = 1000; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.micCount = 5; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.speedOfSoundMps = NAN; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.speedOfSoundMps = 1000.0f; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.frameSamples = 500; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.fftSize = 256; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.updateIntervalMs = 1.0f; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.updateIntervalMs = INFINITY; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.averagingMs = -1.0f; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.averagingMs = 1e9f; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.bandLowHz = 7000.0f; }));
    CHECK(flagged([](audio::BearingConfig& c) { c.bandHighHz = NAN; }));
    CHECK(flagged([](audio::BearingConfig& c) {  // 408 bins, beyond kMaxBandBins
        c.bandLowHz = 10.0f;
        c.bandHighHz = 8000.0f;
        c.sampleRateHz = 8000;
        c.fftSize = 1024;
    }));
    CHECK(flagged([](audio::BearingConfig& c) { c.psrHigh = 1.0f; }));
    {
        audio::BearingConfig c;
        c.updateIntervalMs = 1.0f;
        CHECK(audio::BearingEstimator(c).hopSamples() == c.frameSamples);  // at least one frame
    }

    const auto x = planeWave(good, 0.3, Source::WhiteNoise, 10.0, 2);
    auto unusable = [&x](auto edit) {
        audio::BearingConfig c;
        edit(c);
        audio::BearingEstimator e(c);
        e.process(x.data(), static_cast<int>(x.size() / 4), 4);
        e.noteMissing(100000);
        return !e.valid() && !e.usable() && !e.estimate().valid && e.estimate().confidence == 0.0f &&
               e.estimate().updates == 0u;
    };
    CHECK(unusable([](audio::BearingConfig& c) { c.mics[2].xM = NAN; }));
    CHECK(unusable([](audio::BearingConfig& c) { c.mics[1] = c.mics[0]; }));
    CHECK(unusable([](audio::BearingConfig& c) { c.mics[3] = {2.0f, 0.0f}; }));  // 64 samples away
}

namespace {

/// Everything an estimator reports, compared bit for bit (== on floats).
template <class A, class B>
void checkIdentical(const A& a, const B& b) {
    const audio::BearingEstimate& ea = a.estimate();
    const audio::BearingEstimate& eb = b.estimate();
    CHECK(ea.bearingRad == eb.bearingRad);
    CHECK(ea.confidence == eb.confidence);
    CHECK(ea.mirrorBearingRad == eb.mirrorBearingRad);
    CHECK(ea.ambiguous == eb.ambiguous);
    CHECK(ea.valid == eb.valid);
    CHECK(ea.updates == eb.updates);
    CHECK(a.steeredPower() == b.steeredPower());
    CHECK(a.peakToSidelobe() == b.peakToSidelobe());
    CHECK(a.skippedFrames() == b.skippedFrames());
    REQUIRE(a.pairCount() == b.pairCount());
    for (int p = 0; p < a.pairCount(); ++p) {
        CAPTURE(p);
        CHECK(a.pairDelaySamples(p) == b.pairDelaySamples(p));
        CHECK(a.pair(p).weight() == b.pair(p).weight());
        CHECK(a.pair(p).sidelobeRms() == b.pair(p).sidelobeRms());
        REQUIRE(a.pair(p).maxLag() == b.pair(p).maxLag());
        for (int lag = -a.pair(p).maxLag() - 10; lag <= a.pair(p).maxLag() + 10; ++lag) {
            CHECK(a.pair(p).at(lag) == b.pair(p).at(lag));
        }
    }
}

}  // namespace

TEST_CASE("capacities: the compact instance estimates bit for bit as the default one, within its capacities") {
    static_assert(audio::kCompactBandBins == 177);  // 500-6000 Hz of 512 points at 16 kHz: bins 16..192
    MESSAGE("sizeof BearingEstimator " << sizeof(audio::BearingEstimator) << " B, CompactBearingEstimator "
                                       << sizeof(audio::CompactBearingEstimator) << " B");
    CHECK(sizeof(audio::CompactBearingEstimator) <= 18500u);
    CHECK(sizeof(audio::CompactBearingEstimator) < sizeof(audio::BearingEstimator) / 2);

    audio::BearingConfig frame256;
    frame256.frameSamples = 256;
    frame256.fftSize = 256;
    audio::BearingConfig at8k;
    at8k.sampleRateHz = 8000;
    audio::BearingConfig narrow;
    narrow.bandLowHz = 1000.0f;
    narrow.bandHighHz = 4000.0f;
    const audio::BearingConfig configs[] = {audio::BearingConfig{}, triangle(), pair(), frame256, at8k, narrow};
    int index = 0;
    for (const audio::BearingConfig& cfg : configs) {
        CAPTURE(index);
        ++index;
        audio::BearingEstimator reference(cfg);
        audio::CompactBearingEstimator compact(cfg);
        REQUIRE(reference.valid());
        REQUIRE(compact.valid());
        CHECK(compact.band().firstBin == reference.band().firstBin);
        CHECK(compact.band().lastBin == reference.band().lastBin);
        CHECK(compact.gridSize() == reference.gridSize());
        // Float input in uneven pieces, a bad sample, a gap, then int16 input.
        auto x = planeWave(cfg, 2.4 - 0.9 * index, Source::Clicks, 5.0, 40 + static_cast<std::uint64_t>(index),
                           3u * 4096u + 333u);
        const int mics = cfg.micCount;
        const int frames = static_cast<int>(x.size() / static_cast<std::size_t>(mics));
        x[static_cast<std::size_t>(5000 * mics)] = NAN;
        for (int i = 0; i < frames; i += 333) {
            const int n = std::min(333, frames - i);
            reference.process(x.data() + static_cast<std::ptrdiff_t>(i) * mics, n, mics);
            compact.process(x.data() + static_cast<std::ptrdiff_t>(i) * mics, n, mics);
        }
        checkIdentical(reference, compact);
        reference.noteMissing(3000);
        compact.noteMissing(3000);
        std::vector<std::int16_t> x16(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) {
            const float v = std::isfinite(x[i]) ? x[i] : 0.0f;
            x16[i] = static_cast<std::int16_t>(std::lround(std::clamp(v * 32768.0f, -32768.0f, 32767.0f)));
        }
        reference.process(x16.data(), frames, mics);
        compact.process(x16.data(), frames, mics);
        REQUIRE(compact.estimate().updates >= 10u);
        checkIdentical(reference, compact);
    }

    // Beyond a capacity: handled like any out-of-range config (replaced and flagged), or, for a
    // geometry, unusable.
    audio::BearingConfig fft1024;
    fft1024.fftSize = 1024;
    CHECK_FALSE(audio::CompactBearingEstimator(fft1024).valid());
    CHECK(audio::CompactBearingEstimator(fft1024).usable());
    CHECK(audio::CompactBearingEstimator(fft1024).fftSize() == 512);
    audio::BearingConfig frame1024 = fft1024;
    frame1024.frameSamples = 1024;
    CHECK(audio::CompactBearingEstimator(frame1024).frameSamples() == 512);
    audio::BearingConfig wide;
    wide.bandLowHz = 100.0f;
    wide.bandHighHz = 7000.0f;
    REQUIRE(audio::BearingEstimator(wide).valid());
    CHECK_FALSE(audio::CompactBearingEstimator(wide).valid());
    CHECK(audio::CompactBearingEstimator(wide).band().bins() == audio::kCompactBandBins);
    audio::BearingConfig large;  // a 30 cm square: the diagonal pair is 19.8 samples apart
    for (auto& m : large.mics) m = {3.0f * m.xM, 3.0f * m.yM};
    REQUIRE(audio::BearingEstimator(large).usable());
    CHECK_FALSE(audio::CompactBearingEstimator(large).usable());
    audio::BearingConfig at48k;  // the default square at 48 kHz: also 19.8 samples
    at48k.sampleRateHz = 48000;
    REQUIRE(audio::BearingEstimator(at48k).usable());
    CHECK_FALSE(audio::CompactBearingEstimator(at48k).usable());
}

TEST_CASE("capacities: bearingBand() is the band the estimator uses, in constant expressions too") {
    // The estimator's rule with libm's ceil and floor: [ceil(low N / fs), floor(min(high, fs/2) N / fs)]
    // from bin 2 to 0.8 Nyquist.
    auto expected = [](int n, float rate, float low, float high) {
        const float binsPerHz = static_cast<float>(n) / rate;
        const float top = std::min(high, 0.5f * rate);
        const int first = std::max(2, static_cast<int>(std::ceil(low * binsPerHz)));
        const int last =
            std::min(static_cast<int>(std::floor(top * binsPerHz)), static_cast<int>(0.8f * static_cast<float>(n / 2)));
        return audio::BandBins{first, last};
    };
    static_assert(audio::bearingBand(512, 16000.0f, 500.0f, 6000.0f).firstBin == 16);
    static_assert(audio::bearingBand(512, 16000.0f, 500.0f, 6000.0f).lastBin == 192);
    static_assert(audio::bearingBand(1024, 16000.0f, 500.0f, 6000.0f).count() == 353);
    for (const int rate : {8000, 16000, 44100, 48000}) {
        for (const int fftSize : {64, 128, 256, 512, 1024}) {
            for (const float low : {0.0f, 300.0f, 500.0f, 1234.5f, 3999.9f}) {
                for (const float high : {2000.0f, 6000.0f, 7999.0f, 30000.0f}) {
                    if (!(high > low)) continue;
                    CAPTURE(rate);
                    CAPTURE(fftSize);
                    CAPTURE(low);
                    CAPTURE(high);
                    const audio::BandBins bins = audio::bearingBand(fftSize, static_cast<float>(rate), low, high);
                    const audio::BandBins want = expected(fftSize, static_cast<float>(rate), low, high);
                    CHECK(bins.firstBin == want.firstBin);
                    CHECK(bins.lastBin == want.lastBin);
                    audio::BearingConfig cfg;
                    cfg.sampleRateHz = rate;
                    cfg.frameSamples = fftSize;
                    cfg.fftSize = fftSize;
                    cfg.bandLowHz = low;
                    cfg.bandHighHz = high;
                    const audio::BearingEstimator est(cfg);
                    if (bins.count() < 4 || bins.count() > audio::kMaxBandBins) continue;  // the fallbacks
                    CHECK(est.band().firstBin == bins.firstBin);
                    CHECK(est.band().lastBin == bins.lastBin);
                }
            }
        }
    }
}

TEST_CASE("no allocation while streaming 4-channel audio") {
    const audio::BearingConfig cfg;
    const auto x = planeWave(cfg, -0.4, Source::Clicks, 5.0, 31);
    std::vector<std::int16_t> x16(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) x16[i] = static_cast<std::int16_t>(x[i] * 30000.0f);
    audio::BearingEstimator est(cfg);
    alloc_count::Counts counts;
    {
        alloc_count::Scope scope;
        const int frames = static_cast<int>(x.size() / 4);
        for (int i = 0; i + 160 <= frames; i += 160) {
            est.process(x.data() + 4 * i, 160, 4);
            est.process(x16.data() + 4 * i, 160, 4);
        }
        est.noteMissing(5000);
        est.reset();
        counts = scope.counts();
    }
    CHECK(counts.news == 0);
    CHECK(counts.mallocs == 0);
}

TEST_CASE("positive control: the counter sees operator new and malloc") {
    alloc_count::Counts counts;
    {
        alloc_count::Scope scope;
        void* volatile a = ::operator new(32);
        ::operator delete(a);
        void* volatile raw = std::malloc(64);
        std::free(raw);
        counts = scope.counts();
    }
    CHECK(counts.news >= 1);
    if (alloc_count::mallocCountingActive()) {
        CHECK(counts.mallocs >= 1);
    } else {
        MESSAGE("malloc interposition is off under AddressSanitizer; operator new is still counted");
    }
}
