// SPDX-License-Identifier: MIT
// The detectors: cues against double-precision references, decision wiring against an
// independent re-implementation of the rule, frame-size invariance, bad input and fail-safe
// timing exact to the hop, and no heap while streaming.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "audio_reference.hpp"
#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "lcg.hpp"

namespace audio = earshot::audio;
using reference::medianOf;
using reference::rhoDirect;

namespace {
using support::Lcg;
constexpr int kRate = 16000;

// Background noise of rms `noise` plus, inside [onS, offS), a train of short decaying noise
// bursts at `blowHz` (a jackhammer-like envelope) of rms about `pulse`.
std::vector<float> scene(double seconds, double noise, double pulse, double blowHz, double onS, double offS,
                         std::uint64_t seed) {
    Lcg rng{seed};
    const int n = static_cast<int>(seconds * kRate);
    std::vector<float> x(static_cast<std::size_t>(n));
    const double period = kRate / blowHz;
    for (int i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / kRate;
        double v = noise * rng.normal();
        if (t >= onS && t < offS) {
            const double phase = std::fmod(static_cast<double>(i), period);
            v += pulse * 3.0 * rng.normal() * std::exp(-phase / (0.002 * kRate));
        }
        x[static_cast<std::size_t>(i)] = static_cast<float>(v);
    }
    return x;
}

template <class Detector>
std::vector<audio::HopReport> runChunks(Detector& det, const std::vector<float>& x, int chunk) {
    std::vector<audio::HopReport> out;
    out.reserve(x.size() / static_cast<std::size_t>(det.hopSamples()) + 1);
    auto sink = [&](const audio::HopReport& r) { out.push_back(r); };
    for (std::size_t i = 0; i < x.size(); i += static_cast<std::size_t>(chunk)) {
        const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(chunk), x.size() - i));
        det.process(x.data() + i, n, sink);
    }
    return out;
}

bool sameReports(const std::vector<audio::HopReport>& a, const std::vector<audio::HopReport>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        const auto& p = a[i];
        const auto& q = b[i];
        auto eq = [](float u, float v) { return std::memcmp(&u, &v, sizeof u) == 0; };  // bitwise, NaN-safe
        if (p.endSample != q.endSample || p.state != q.state || p.fault != q.fault || !eq(p.snrDb, q.snrDb) ||
            !eq(p.periodicity, q.periodicity) || !eq(p.impulsiveness, q.impulsiveness) || !eq(p.score, q.score) ||
            !eq(p.rms, q.rms) || !eq(p.floorRms, q.floorRms) || !eq(p.shape, q.shape)) {
            return false;
        }
    }
    return true;
}

bool allFinite(const std::vector<audio::HopReport>& r) {
    for (const auto& h : r) {
        if (!std::isfinite(h.snrDb) || !std::isfinite(h.periodicity) || !std::isfinite(h.impulsiveness) ||
            !std::isfinite(h.score) || !std::isfinite(h.rms) || !std::isfinite(h.floorRms) || !std::isfinite(h.shape)) {
            return false;
        }
    }
    return true;
}

/// The three detectors over the same input in 160-sample chunks; every cue of every report must
/// be finite.
struct AllDetectors {
    explicit AllDetectors(const std::vector<float>& x)
        : paperHops(runChunks(paper, x, 160)),
          robustHops(runChunks(robust, x, 160)),
          energyHops(runChunks(energy, x, 160)) {
        CHECK(allFinite(paperHops));
        CHECK(allFinite(robustHops));
        CHECK(allFinite(energyHops));
    }
    audio::PaperDetector paper;
    audio::RobustDetector robust;
    audio::EnergyDetector energy;
    std::vector<audio::HopReport> paperHops;
    std::vector<audio::HopReport> robustHops;
    std::vector<audio::HopReport> energyHops;
};

/// Detector fed in chunks of each size gives bit-for-bit the reports of one whole call.
template <class Detector>
void checkChunkInvariant(const std::vector<float>& x, const int* chunks, int chunkCount, const char* name) {
    Detector whole;
    const auto ref = runChunks(whole, x, static_cast<int>(x.size()));
    REQUIRE(ref.size() == x.size() / static_cast<std::size_t>(whole.hopSamples()));
    for (int i = 0; i < chunkCount; ++i) {
        Detector d;
        CHECK_MESSAGE(sameReports(runChunks(d, x, chunks[i]), ref), name << ", chunk " << chunks[i]);
    }
}
}  // namespace

TEST_CASE("PaperDetector: frame RMS, median floor, SNR and f_peak equal direct double computations") {
    audio::PaperDetector det;  // N = 256, hop 64, M = 750, K = 250, lags 7..25
    REQUIRE(det.valid());
    REQUIRE(det.hopSamples() == 64);
    REQUIRE(det.frameSamples() == 256);
    const auto x = scene(6.0, 0.05, 0.1, 21.0, 2.0, 4.5, 7);
    const auto reports = runChunks(det, x, 160);
    const int hop = det.hopSamples();
    const int frame = det.frameSamples();
    std::vector<double> rmsHistory;
    double worstRms = 0.0, worstFloor = 0.0, worstSnr = 0.0, worstPeak = 0.0;
    for (std::size_t k = 0; k < reports.size(); ++k) {
        const int end = static_cast<int>(k + 1) * hop;
        REQUIRE(reports[k].endSample == static_cast<std::uint64_t>(end));
        if (end < frame) {
            continue;
        }
        double sum = 0.0;
        for (int i = end - frame; i < end; ++i) {
            sum += static_cast<double>(x[static_cast<std::size_t>(i)]) *
                   static_cast<double>(x[static_cast<std::size_t>(i)]);
        }
        const double rms = std::sqrt(sum / frame);
        worstRms = std::max(worstRms, std::fabs(static_cast<double>(reports[k].rms) - rms) / rms);
        if (!rmsHistory.empty()) {
            const std::size_t m = std::min<std::size_t>(rmsHistory.size(), 750);
            const double floor =
                medianOf(std::vector<double>(rmsHistory.end() - static_cast<std::ptrdiff_t>(m), rmsHistory.end()));
            worstFloor = std::max(worstFloor, std::fabs(static_cast<double>(reports[k].floorRms) - floor) / floor);
            worstSnr =
                std::max(worstSnr, std::fabs(static_cast<double>(reports[k].snrDb) - 10.0 * std::log10(rms / floor)));
        }
        rmsHistory.push_back(rms);
        if (rmsHistory.size() >= 50) {
            const std::size_t kk = std::min<std::size_t>(rmsHistory.size(), 250);
            const std::vector<double> w(rmsHistory.end() - static_cast<std::ptrdiff_t>(kk), rmsHistory.end());
            double peak = -1.0;
            for (int tau = 7; tau <= 25; ++tau) {
                peak = std::max(peak, rhoDirect(w, tau));
            }
            worstPeak = std::max(worstPeak, std::fabs(static_cast<double>(reports[k].periodicity) - peak));
        }
    }
    MESSAGE("worst relative RMS error " << worstRms << ", floor " << worstFloor << ", SNR dB " << worstSnr
                                        << ", f_peak " << worstPeak);
    CHECK(worstRms < 1e-4);
    CHECK(worstFloor < 1e-4);
    CHECK(worstSnr < 1e-3);
    CHECK(worstPeak < 2e-3);
}

TEST_CASE("PaperDetector: the state follows the printed rule with 180/400 ms delays, exact to the hop") {
    audio::PaperDetector det;
    // Quiet noise, loud noise amplitude-modulated at 20 Hz (every 16 ms frame is above the floor,
    // which a sparse pulse train is not), then digital silence: in noise the paper's detector
    // latches (its OFF rule needs low SNR and low periodicity together), silence releases it.
    Lcg rng{11};
    std::vector<float> x(static_cast<std::size_t>(14 * kRate));
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double t = static_cast<double>(i) / kRate;
        double v = 0.02 * rng.normal();
        if (t >= 4.0 && t < 7.0) {
            v += 0.2 * rng.normal() * (1.0 + 0.9 * std::sin(6.283185307179586 * 20.0 * t));
        }
        x[i] = static_cast<float>(t >= 7.0 ? 0.0 : v);
    }
    const auto r = runChunks(det, x, 333);
    // Independent implementation of the rule on the reported cues.
    int state = 0, run = 0, transitions = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
        if (k >= 3) {  // cues exist once a full frame has been seen
            const bool on = r[k].snrDb >= 2.0f && r[k].periodicity >= 0.22f;
            const bool off = r[k].snrDb < -1.0f && r[k].periodicity < 0.12f;
            const bool toward = state == 0 ? on : off;
            run = toward ? run + 1 : 0;
            if (run >= (state == 0 ? 45 : 100)) {
                state = 1 - state;
                run = 0;
                ++transitions;
            }
        }
        REQUIRE(r[k].state == state);
    }
    CHECK(transitions >= 2);  // the stream really switches ON and OFF
}

TEST_CASE("RobustDetector: the state follows hysteresis on the score, 60/200 ms delays, 40 ms early release") {
    // Two bursts: a long one, and one short enough that its ON state is released by the
    // early-release rule (within 300 ms of turning ON, 40 ms of a score below 0.5).
    auto x = scene(14.0, 0.02, 0.06, 24.0, 4.0, 9.0, 5);
    const auto shortBurst = scene(14.0, 0.0, 0.06, 24.0, 11.0, 11.25, 6);
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] += shortBurst[i];
    }
    audio::RobustDetector det;
    const auto r = runChunks(det, x, 160);
    int state = 0, run = 0, low = 0, age = 0, transitions = 0, early = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
        if (k >= 1) {
            const bool on = r[k].score >= 0.5f;
            const bool off = r[k].score < 0.2f;
            const bool toward = state == 0 ? on : off;
            run = toward ? run + 1 : 0;
            if (run >= (state == 0 ? 15 : 50)) {
                state = 1 - state;
                run = 0;
                ++transitions;
            }
            low = r[k].score < 0.5f ? low + 1 : 0;
            age = state == 1 ? std::min(age + 1, 75) : 0;
            if (state == 1 && age < 75 && low >= 10) {
                state = 0;
                run = 0;
                age = 0;
                ++transitions;
                ++early;
            }
        }
        REQUIRE(r[k].state == state);
    }
    CHECK(transitions == 4);
    CHECK(early == 1);
}

TEST_CASE("RobustDetector: detects a pulse train within 300 ms and releases within 600 ms") {
    for (double blowHz : {16.0, 22.0, 31.0}) {
        audio::RobustDetector det;
        const auto x = scene(12.0, 0.02, 0.04, blowHz, 5.0, 8.0, static_cast<std::uint64_t>(blowHz));
        const auto r = runChunks(det, x, 160);
        double onS = -1.0, offS = -1.0;
        for (const auto& h : r) {
            const double t = static_cast<double>(h.endSample) / kRate;
            if (t < 5.0) {
                REQUIRE(h.state == 0);
            } else if (h.state == 1 && onS < 0.0) {
                onS = t;
            } else if (t >= 8.0 && h.state == 0 && offS < 0.0) {
                offS = t;
            }
        }
        INFO("blow rate " << blowHz << " Hz: ON at " << onS << " s, OFF at " << offS << " s");
        CHECK(onS > 5.0);
        CHECK(onS <= 5.3);
        CHECK(offS >= 8.0);
        CHECK(offS <= 8.6);
    }
}

TEST_CASE("A sinusoidally modulated noise (an engine) in the band does not turn RobustDetector ON") {
    Lcg rng{3};
    std::vector<float> x(static_cast<std::size_t>(10 * kRate));
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double t = static_cast<double>(i) / kRate;
        const double mod = t > 3.0 ? 1.0 + 0.9 * std::sin(6.283185307179586 * 22.0 * t) : 1.0;
        x[i] = static_cast<float>(0.05 * rng.normal() * mod);
    }
    audio::RobustDetector det;
    const auto r = runChunks(det, x, 160);
    int on = 0;
    for (const auto& h : r) {
        on += h.state;
    }
    CHECK(on == 0);
}

namespace {
// Fraction of hops ON.
template <class Detector>
double onFraction(Detector& det, const std::vector<float>& x) {
    const auto r = runChunks(det, x, 160);
    int on = 0;
    for (const auto& h : r) {
        on += h.state;
    }
    return static_cast<double>(on) / static_cast<double>(r.size());
}
}  // namespace

TEST_CASE("An engine firing at 45-90 Hz, whose envelope repeats at in-band multiples, stays OFF") {
    // Impulsive firing (a narrow pulse per cycle): its crest and pulse shape look like blows,
    // and its period T0 is below the band, so the band sees 2 T0 or 3 T0. The reduced
    // configuration (RobustConfig::v1, without these tests) is the positive control at every rate.
    for (double firingHz : {45.0, 50.0, 60.0, 90.0}) {
        Lcg rng{static_cast<std::uint64_t>(firingHz)};
        std::vector<float> x(static_cast<std::size_t>(12 * kRate));
        for (std::size_t i = 0; i < x.size(); ++i) {
            const double t = static_cast<double>(i) / kRate;
            const double phase = 6.283185307179586 * firingHz * t * (1.0 + 0.01 * std::sin(0.6 * t));
            const double pulse = 0.2 + 3.0 * std::pow(std::max(0.0, std::cos(phase)), 20.0);
            x[i] = static_cast<float>(0.02 * rng.normal() + (t > 3.0 ? 0.03 * rng.normal() * pulse : 0.0));
        }
        audio::RobustDetector det;
        audio::RobustDetector old(audio::RobustConfig::v1());
        const double now = onFraction(det, x);
        const double before = onFraction(old, x);
        INFO("firing " << firingHz << " Hz: ON " << now << " (reduced configuration " << before << ")");
        CHECK(now == 0.0);
        CHECK(before > 0.2);
    }
}

TEST_CASE("The band edge holds for the peak's sub-hop position: 34 Hz blows are detected, 38 Hz pulses are not") {
    // 38 Hz repeats every 6.6 hops, below the band's 7 (35.7 Hz), though lag 7 is a local peak
    // of rho (a chainsaw's envelope looks like this). At 22.05 and 44.1 kHz the hop is 3.99 ms,
    // so the edge falls between lags. The reduced configuration, which takes the nearest lag, is
    // the positive control at 16 kHz.
    auto train = [](int rate, double blowHz, std::uint64_t seed) {
        Lcg rng{seed};
        std::vector<float> x(static_cast<std::size_t>(12 * rate));
        const double period = rate / blowHz;
        for (std::size_t i = 0; i < x.size(); ++i) {
            const double t = static_cast<double>(i) / rate;
            double v = 0.02 * rng.normal();
            if (t >= 3.0 && t < 11.0) {
                v += 0.15 * rng.normal() * std::exp(-std::fmod(static_cast<double>(i), period) / (0.002 * rate));
            }
            x[i] = static_cast<float>(v);
        }
        return x;
    };
    for (int rate : {16000, 22050, 44100, 48000}) {
        audio::RobustConfig cfg;
        cfg.sampleRateHz = rate;
        audio::RobustDetector fastDet(cfg);
        audio::RobustDetector edgeDet(cfg);
        const double fastNow = onFraction(fastDet, train(rate, 38.0, 38));
        const double edgeNow = onFraction(edgeDet, train(rate, 34.0, 34));
        INFO(rate << " Hz: 38 Hz pulses ON " << fastNow << ", 34 Hz blows ON " << edgeNow);
        CHECK(fastNow <= 0.01);
        CHECK(edgeNow > 0.6);
    }
    audio::RobustDetector old(audio::RobustConfig::v1());
    const double fastBefore = onFraction(old, train(16000, 38.0, 38));
    INFO("reduced configuration, 38 Hz: ON " << fastBefore);
    CHECK(fastBefore > 0.3);
}

TEST_CASE(
    "Reverberant slams in quick succession (flutter echo): ON under a fifth of the reduced configuration's time") {
    // Each slam: a 10 ms noise impact, repeated by a flutter echo (10-70 ms spacing, 0.5-0.8
    // per reflection, so the echo train looks periodic in the band) over a diffuse tail.
    Lcg rng{41};
    const int n = 30 * kRate;
    std::vector<double> acc(static_cast<std::size_t>(n + 2 * kRate), 0.0);
    double t = 1.0;
    while (t < 28.0) {
        const int group = 2 + static_cast<int>(rng.uniform() * 4.0);
        for (int g = 0; g < group; ++g) {
            const int at = static_cast<int>(t * kRate);
            const double spacing = 0.010 + 0.060 * rng.uniform();
            const double perEcho = 0.5 + 0.3 * rng.uniform();
            const double rt60 = 0.3 + 1.2 * rng.uniform();
            std::vector<double> impact(static_cast<std::size_t>(0.05 * kRate));
            for (std::size_t i = 0; i < impact.size(); ++i) {
                impact[i] = rng.normal() * std::exp(-static_cast<double>(i) / (0.01 * kRate));
            }
            double gain = 1.0;
            for (int e = 0; e < 40; ++e, gain *= perEcho) {
                const int off = at + static_cast<int>(e * spacing * kRate);
                for (std::size_t i = 0; i < impact.size(); ++i) {
                    acc[static_cast<std::size_t>(off) + i] += gain * impact[i];
                }
            }
            for (int i = 0; i < static_cast<int>(1.5 * kRate); ++i) {
                acc[static_cast<std::size_t>(at + i)] += 0.3 * rng.normal() * std::exp(-6.9 * i / (rt60 * kRate));
            }
            t += 0.3 + 0.7 * rng.uniform();
        }
        t += 1.0 + 2.0 * rng.uniform();
    }
    std::vector<float> x(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = static_cast<float>(0.01 * rng.normal() + 0.05 * acc[i]);
    }
    audio::RobustDetector det;
    audio::RobustDetector old(audio::RobustConfig::v1());
    const double now = onFraction(det, x);
    const double before = onFraction(old, x);
    INFO("ON " << now << " of the time (reduced configuration " << before << ")");
    CHECK(now <= 0.02);
    CHECK(now < 0.2 * before);
}

TEST_CASE("A gap that ends a hop drops the samples before it: nothing carries into the next hop") {
    // Two streams that differ only in the samples just before a gap must report identically
    // from the gap on: those samples belong to a fault hop, which the analysis leaves out.
    const auto x = scene(4.0, 0.02, 0.06, 24.0, 1.0, 3.5, 8);
    const int split = 2 * kRate;  // hop-aligned (64-sample hops)
    audio::RobustDetector a;
    audio::RobustDetector b;
    std::vector<audio::HopReport> ra, rb;
    auto sinkA = [&](const audio::HopReport& h) { ra.push_back(h); };
    auto sinkB = [&](const audio::HopReport& h) { rb.push_back(h); };
    a.process(x.data(), split, sinkA);
    b.process(x.data(), split, sinkB);
    std::vector<float> loud(10, 0.9f);  // the part-filled first sub-block of the next hop
    std::vector<float> quiet(10, 0.0f);
    a.process(loud.data(), 10, sinkA);
    b.process(quiet.data(), 10, sinkB);
    a.noteMissing(54, sinkA);
    b.noteMissing(54, sinkB);
    const std::size_t gapHop = ra.size() - 1;
    a.process(x.data() + split, static_cast<int>(x.size()) - split, sinkA);
    b.process(x.data() + split, static_cast<int>(x.size()) - split, sinkB);
    REQUIRE(ra.size() == rb.size());
    CHECK(ra[gapHop].fault == 1);
    for (std::size_t k = gapHop; k < ra.size(); ++k) {
        REQUIRE(ra[k].state == rb[k].state);
        REQUIRE(ra[k].score == rb[k].score);
        REQUIRE(ra[k].impulsiveness == rb[k].impulsiveness);
        REQUIRE(ra[k].snrDb == rb[k].snrDb);
    }
}

TEST_CASE("Frame lengths of 1 sample to the whole file give identical hop outputs") {
    auto x = scene(6.0, 0.03, 0.08, 25.0, 2.0, 4.0, 99);
    // Include every kind of awkward input: DC, clipping, digital silence, NaN and Inf.
    for (std::size_t i = 40000; i < 44000; ++i) {
        x[i] = 0.0f;
    }
    for (std::size_t i = 60000; i < 62000; ++i) {
        x[i] = x[i] > 0.0f ? 1.0f : -1.0f;
    }
    for (std::size_t i = 70000; i < 72000; ++i) {
        x[i] += 0.5f;
    }
    x[80000] = std::numeric_limits<float>::quiet_NaN();
    x[81000] = std::numeric_limits<float>::infinity();
    x[82000] = 1e30f;  // finite but absurd: its square would overflow the sums
    const int chunks[] = {1, 7, 64, 160, 441, 3 * kRate};
    const int count = static_cast<int>(sizeof chunks / sizeof chunks[0]);
    checkChunkInvariant<audio::PaperDetector>(x, chunks, count, "paper");
    checkChunkInvariant<audio::RobustDetector>(x, chunks, count, "robust");
    checkChunkInvariant<audio::EnergyDetector>(x, chunks, count, "energy");
}

TEST_CASE("Digital silence, DC offset and clipping: finite cues, no faults, robust stays OFF") {
    std::vector<std::vector<float>> inputs;
    inputs.emplace_back(static_cast<std::size_t>(5 * kRate), 0.0f);  // digital silence
    inputs.emplace_back(static_cast<std::size_t>(5 * kRate), 0.5f);  // pure DC
    {
        Lcg rng{8};
        std::vector<float> clip(static_cast<std::size_t>(5 * kRate));
        for (auto& v : clip) {
            v = static_cast<float>(std::clamp(3.0 * rng.normal(), -1.0, 1.0));  // heavily clipped noise
        }
        inputs.push_back(clip);
    }
    for (const auto& x : inputs) {
        const AllDetectors all(x);
        CHECK(all.paper.faultCount() == 0);
        CHECK(all.robust.faultCount() == 0);
        int on = 0;
        for (const auto& h : all.robustHops) {
            on += h.state;
        }
        CHECK(on == 0);
    }
}

TEST_CASE("NaN samples: counted fault hops, fail-safe ON after 100 ms, released after the recovery time") {
    for (int detector = 0; detector < 2; ++detector) {
        auto x = scene(6.0, 0.02, 0.0, 20.0, 0.0, 0.0, 21);
        // One isolated NaN in hop 50, then NaNs over hops 100 .. 137 (150 ms starting on a hop boundary).
        x[50 * 64 + 10] = std::numeric_limits<float>::quiet_NaN();
        for (int i = 100 * 64; i < 100 * 64 + 2400; ++i) {
            x[static_cast<std::size_t>(i)] = std::numeric_limits<float>::quiet_NaN();
        }
        std::vector<audio::HopReport> r;
        std::uint32_t faults = 0;
        int recoverHops = 0;
        if (detector == 0) {
            audio::RobustDetector d;
            r = runChunks(d, x, 100);
            faults = d.faultCount();
            recoverHops = 125;  // 500 ms
        } else {
            audio::PaperDetector d;
            r = runChunks(d, x, 100);
            faults = d.faultCount();
            recoverHops = 250;  // 1000 ms
        }
        INFO("detector " << (detector == 0 ? "robust" : "paper"));
        CHECK(faults == 1 + 38);
        CHECK(r[50].fault == 1);
        CHECK(r[50].state == 0);  // a single bad sample does not flip the state
        CHECK(r[49].fault == 0);
        CHECK(r[51].fault == 0);
        CHECK(r[123].fault == 1);  // 24th fault hop: not yet
        CHECK(r[123].state == 0);
        CHECK(r[124].fault == 2);  // 25th consecutive fault hop = 100 ms: fail-safe ON
        CHECK(r[124].state == 1);
        const std::size_t release = static_cast<std::size_t>(138 + recoverHops - 1);
        CHECK(r[release - 1].state == 1);
        CHECK(r[release - 1].fault == 2);
        CHECK(r[release].fault == 0);
        CHECK(r[release].state == 0);
        CHECK(allFinite(r));
    }
}

TEST_CASE("Absurd finite samples (1e30) are faults like NaN and never poison the cues") {
    auto x = scene(4.0, 0.02, 0.05, 20.0, 1.0, 3.0, 23);
    x[20000] = 1e30f;
    x[30000] = -3e38f;
    const AllDetectors all(x);
    CHECK(all.paper.faultCount() == 2);
    CHECK(all.robust.faultCount() == 2);
    CHECK(all.energy.faultCount() == 2);
    CHECK(all.robustHops[20000 / 64].fault == 1);
}

TEST_CASE("noteMissing: time advances exactly, a stopped stream forces ON after the timeout") {
    audio::RobustDetector det;
    std::vector<audio::HopReport> r;
    auto sink = [&](const audio::HopReport& h) { r.push_back(h); };
    const auto x = scene(2.0, 0.02, 0.0, 20.0, 0.0, 0.0, 4);
    det.process(x.data(), 16000, sink);          // 1 s: hops 0..249
    det.noteMissing(16000 + 32, sink);           // 1 s and half a hop lost: hops 250..499 + half of 500
    det.process(x.data() + 16000, 16000, sink);  // completes hop 500 (a fault hop), then 501..749
    REQUIRE(r.size() == 750);
    CHECK(r.back().endSample == 48032 - 32);
    for (std::size_t k = 0; k < r.size(); ++k) {
        REQUIRE(r[k].endSample == 64 * (k + 1));
    }
    CHECK(r[249].fault == 0);
    CHECK(r[250 + 23].fault == 1);  // 24 fault hops = 96 ms: not yet
    CHECK(r[250 + 23].state == 0);
    CHECK(r[250 + 24].fault == 2);  // 25 fault hops = 100 ms: fail-safe ON
    CHECK(r[250 + 24].state == 1);
    CHECK(r[500].fault == 2);
    CHECK(r[624].state == 1);  // clean hops 501..624: 124 of the 125 needed (500 ms)
    CHECK(r[625].fault == 0);
    CHECK(r[625].state == 0);
    CHECK(det.faultCount() == 251);
}

TEST_CASE("int16 input equals float input of x / 32768") {
    Lcg rng{77};
    std::vector<std::int16_t> pcm(static_cast<std::size_t>(3 * kRate));
    std::vector<float> f(pcm.size());
    for (std::size_t i = 0; i < pcm.size(); ++i) {
        const double burst = (i / 800) % 2 == 0 ? 8000.0 : 800.0;
        pcm[i] = static_cast<std::int16_t>(std::clamp(burst * rng.normal(), -32768.0, 32767.0));
        f[i] = static_cast<float>(pcm[i]) / 32768.0f;
    }
    audio::RobustDetector a;
    audio::RobustDetector b;
    std::vector<audio::HopReport> ra, rb;
    a.process(pcm.data(), static_cast<int>(pcm.size()), [&](const audio::HopReport& h) { ra.push_back(h); });
    b.process(f.data(), static_cast<int>(f.size()), [&](const audio::HopReport& h) { rb.push_back(h); });
    CHECK(sameReports(ra, rb));
}

TEST_CASE("A non-finite time in an EnergyConfig falls back to the default and is flagged") {
    audio::EnergyConfig bad;
    bad.faultTimeoutMs = std::numeric_limits<float>::quiet_NaN();
    bad.onDelayMs = std::numeric_limits<float>::infinity();
    audio::EnergyDetector det(bad);
    CHECK_FALSE(det.valid());
    // The fail-safe keeps the default 100 ms: 50 ms of NaN samples are fault hops, not yet ON.
    std::vector<float> nan(800, std::numeric_limits<float>::quiet_NaN());
    int faultHops = 0;
    int failSafeHops = 0;
    det.process(nan.data(), static_cast<int>(nan.size()), [&](const audio::HopReport& r) {
        faultHops += r.fault == 1 ? 1 : 0;
        failSafeHops += r.fault == 2 ? 1 : 0;
    });
    CHECK(faultHops == 12);
    CHECK(failSafeHops == 0);
    audio::EnergyDetector good{audio::EnergyConfig{}};
    CHECK(good.valid());
}

TEST_CASE("Sample rates 8-48 kHz give 4 ms hops, out-of-range configs are clamped and flagged") {
    struct Case {
        int rate;
        int hop;
    };
    for (const Case c : {Case{8000, 32}, Case{16000, 64}, Case{22050, 88}, Case{44100, 176}, Case{48000, 192}}) {
        audio::DetectorConfig pc;
        pc.sampleRateHz = c.rate;
        audio::RobustConfig rc;
        rc.sampleRateHz = c.rate;
        audio::PaperDetector p(pc);
        audio::RobustDetector r(rc);
        CHECK(p.valid());
        CHECK(r.valid());
        CHECK(p.hopSamples() == c.hop);
        CHECK(r.hopSamples() == c.hop);
        CHECK(p.sampleRateHz() == c.rate);
    }
    audio::DetectorConfig high;
    high.sampleRateHz = 96000;
    audio::PaperDetector p(high);
    CHECK_FALSE(p.valid());
    CHECK(p.sampleRateHz() == 48000);
    audio::RobustConfig bad;
    bad.hopMs = -1.0f;
    bad.scoreOn = std::numeric_limits<float>::quiet_NaN();
    audio::RobustDetector r(bad);
    CHECK_FALSE(r.valid());
    CHECK(r.hopSamples() >= 1);
    // Still runs safely.
    std::vector<float> x(1000, 0.1f);
    int hops = 0;
    r.process(x.data(), static_cast<int>(x.size()), [&](const audio::HopReport&) { ++hops; });
    CHECK(hops > 0);
}

TEST_CASE("The detectors at 44.1 kHz still detect a pulse train") {
    Lcg rng{5};
    const int rate = 44100;
    std::vector<float> x(static_cast<std::size_t>(8 * rate));
    const double period = rate / 20.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double t = static_cast<double>(i) / rate;
        double v = 0.02 * rng.normal();
        if (t > 3.0 && t < 6.0) {
            v += 0.12 * rng.normal() * std::exp(-std::fmod(static_cast<double>(i), period) / (0.002 * rate));
        }
        x[i] = static_cast<float>(v);
    }
    audio::RobustConfig cfg;
    cfg.sampleRateHz = rate;
    audio::RobustDetector det(cfg);
    int onHops = 0;
    det.process(x.data(), static_cast<int>(x.size()), [&](const audio::HopReport& h) { onHops += h.state; });
    CHECK(onHops > static_cast<int>(2.5 / 0.00399));
}

TEST_CASE("Streaming allocates nothing (with a positive control)") {
    {
        alloc_count::Scope scope;
        std::vector<int> v(16);
        v[3] = 1;
        CHECK(scope.counts().total() > 0);  // the counter counts
    }
    const auto x = scene(10.0, 0.03, 0.08, 25.0, 3.0, 7.0, 17);
    audio::PaperDetector paper;
    audio::RobustDetector robust;
    audio::EnergyDetector energy;
    std::uint64_t on = 0;
    auto sink = [&](const audio::HopReport& h) { on += h.state; };
    alloc_count::Scope scope;
    for (std::size_t i = 0; i < x.size(); i += 160) {
        paper.process(x.data() + i, 160, sink);
        robust.process(x.data() + i, 160, sink);
        energy.process(x.data() + i, 160, sink);
    }
    robust.noteMissing(4000, sink);
    paper.reset();
    const auto counts = scope.counts();
    CHECK(counts.total() == 0);
    CHECK(on > 0);
}
