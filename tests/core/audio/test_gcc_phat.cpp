// SPDX-License-Identifier: MIT
// GCC-PHAT: the correlation of an analytic delay spectrum against its closed form, and the
// delay of synthetic microphone pairs (exact fractional delays, independent noise) against the
// delay applied.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "doa_signals.hpp"
#include "earshot/audio/bearing_estimator.hpp"
#include "earshot/audio/fft.hpp"
#include "earshot/audio/gcc_phat.hpp"
#include "lcg.hpp"

namespace audio = earshot::audio;
using doa_test::kPi;
using support::Lcg;

namespace {

constexpr int kN = 1024;
const audio::SpectralBand kBand{kN, 32, 384};  // 500-6000 Hz at 16 kHz

/// Packed spectra of a pure delay: X_a = e^{-i w d}, X_b = 1 in the band.
void delaySpectra(double d, std::vector<float>& a, std::vector<float>& b) {
    a.assign(kN, 0.0f);
    b.assign(kN, 0.0f);
    for (int k = kBand.firstBin; k <= kBand.lastBin; ++k) {
        const double w = 2.0 * kPi * k / kN;
        a[static_cast<std::size_t>(2 * k)] = static_cast<float>(std::cos(w * d));
        a[static_cast<std::size_t>(2 * k + 1)] = static_cast<float>(-std::sin(w * d));
        b[static_cast<std::size_t>(2 * k)] = 1.0f;
    }
}

/// The closed form of the normalised correlation of a pure delay d at lag tau.
double analyticR(double tau, double d) {
    double s = 0.0;
    for (int k = kBand.firstBin; k <= kBand.lastBin; ++k) s += std::cos(2.0 * kPi * k / kN * (tau - d));
    return s / kBand.bins();
}

}  // namespace

TEST_CASE("GccPhat: a pure delay correlates to its closed form, its peak is the delay to 0.01 sample") {
    constexpr int kMaxLag = 10;
    audio::RealFft fft(kN);
    std::vector<float> work(kN);
    for (double d : {0.0, 0.5, -0.5, 0.37, 3.3, -7.77, 9.6, -9.9, 10.0, -10.0}) {
        CAPTURE(d);
        audio::GccPhat g;
        g.configure(kBand, kMaxLag);
        std::vector<float> a, b;
        delaySpectra(d, a, b);
        g.accumulate(a.data(), b.data(), 0.0f);
        CHECK(g.weight() == doctest::Approx(1.0));
        g.correlate(fft, work.data());
        // Integer lags against the closed form, and the sidelobe RMS over the next lags out.
        double worstAt = 0.0;
        for (int lag = -kMaxLag - audio::GccPhat::kHalo; lag <= kMaxLag + audio::GccPhat::kHalo; ++lag) {
            worstAt = std::max(worstAt, std::fabs(g.at(lag) - analyticR(lag, d)));
        }
        CHECK(worstAt < 2e-5);
        double side2 = 0.0;
        int count = 0;
        const int kept = kMaxLag + audio::GccPhat::kHalo;
        for (int lag = kept + 1; lag <= kept + audio::GccPhat::kSidelobeLags; ++lag) {
            side2 += analyticR(lag, d) * analyticR(lag, d) + analyticR(-lag, d) * analyticR(-lag, d);
            count += 2;
        }
        CHECK(g.sidelobeRms() == doctest::Approx(std::sqrt(side2 / count)).epsilon(1e-3));
        // Fractional lags: the band-limited interpolation, and the coarse cubic one.
        double worstSinc = 0.0;
        double worstCubic = 0.0;
        for (double tau = -kMaxLag - 1.0; tau <= kMaxLag + 1.0; tau += 0.0371) {
            worstSinc = std::max(worstSinc, std::fabs(g.interpolate(static_cast<float>(tau)) - analyticR(tau, d)));
            worstCubic =
                std::max(worstCubic, std::fabs(g.interpolateCubic(static_cast<float>(tau)) - analyticR(tau, d)));
        }
        CHECK(worstSinc < 0.005);
        CHECK(worstCubic < 0.2);
        const auto peak = g.peak();
        CHECK(std::fabs(peak.lagSamples - d) < 0.01);
        CHECK(peak.value > 0.99f);
        CHECK(peak.value < 1.01f);
        // Outside the kept lags and the interpolation range: 0, never a read out of bounds.
        CHECK(g.at(kMaxLag + audio::GccPhat::kHalo + 1) == 0.0f);
        CHECK(g.interpolate(kMaxLag + 1.5f) == 0.0f);
        CHECK(g.interpolate(NAN) == 0.0f);
        CHECK(g.interpolateCubic(-kMaxLag - 1.5f) == 0.0f);
    }
}

TEST_CASE("GccPhat: averaging weight, ageing and silence") {
    audio::RealFft fft(kN);
    std::vector<float> work(kN);
    std::vector<float> a, b;
    delaySpectra(2.25, a, b);
    audio::GccPhat g;
    g.configure(kBand, 8);
    const float lambda = 0.75f;
    double expected = 0.0;
    for (int i = 0; i < 5; ++i) {
        g.accumulate(a.data(), b.data(), lambda);
        expected = lambda * expected + (1.0 - lambda);
    }
    CHECK(g.weight() == doctest::Approx(expected).epsilon(1e-6));
    g.correlate(fft, work.data());
    const auto before = g.peak();
    // Ageing scales the average and its weight alike: the normalised correlation is unchanged.
    g.age(lambda);
    CHECK(g.weight() == doctest::Approx(expected * lambda).epsilon(1e-6));
    g.correlate(fft, work.data());
    CHECK(g.peak().lagSamples == doctest::Approx(before.lagSamples).epsilon(1e-5));
    CHECK(g.peak().value == doctest::Approx(before.value).epsilon(1e-4));
    // Silent frames (zero spectra) carry no phase: they add weight but nothing to the average.
    std::vector<float> zero(kN, 0.0f);
    for (int i = 0; i < 40; ++i) g.accumulate(zero.data(), zero.data(), lambda);
    g.correlate(fft, work.data());
    CHECK(std::isfinite(g.peak().value));
    CHECK(std::fabs(g.peak().value) < 1e-4f);
    // Never configured past its capacity, and a wrong-size FFT leaves r at 0.
    audio::GccPhat big;
    big.configure(audio::SpectralBand{kN, 0, 5000}, 1000);
    CHECK(big.maxLag() == audio::kMaxLagSamples);
    big.accumulate(a.data(), b.data(), 0.0f);
    audio::RealFft other(512);
    big.correlate(other, work.data());
    CHECK(big.peak().value == 0.0f);
}

TEST_CASE("GccPhat: capacities clamp the band and the lags, and change no value that fits") {
    using Compact = audio::BasicGccPhat<audio::kCompactBandBins, audio::kCompactLagSamples>;
    constexpr int kSmallN = 512;
    const audio::SpectralBand band{kSmallN, 16, 192};  // 500-6000 Hz at 16 kHz: 177 bins
    audio::RealFft fft(kSmallN);
    std::vector<float> work(kSmallN);
    Lcg rng{4};
    std::vector<float> a(kSmallN), b(kSmallN);
    audio::GccPhat full;
    Compact compact;
    full.configure(band, 9);
    compact.configure(band, 9);
    for (int frame = 0; frame < 6; ++frame) {
        for (int i = 0; i < kSmallN; ++i) {
            a[static_cast<std::size_t>(i)] = static_cast<float>(rng.normal());
            b[static_cast<std::size_t>(i)] = static_cast<float>(rng.normal());
        }
        full.accumulate(a.data(), b.data(), 0.7f);
        compact.accumulate(a.data(), b.data(), 0.7f);
    }
    full.correlate(fft, work.data());
    compact.correlate(fft, work.data());
    for (int lag = -20; lag <= 20; ++lag) CHECK(full.at(lag) == compact.at(lag));
    CHECK(full.sidelobeRms() == compact.sidelobeRms());
    CHECK(full.peak().lagSamples == compact.peak().lagSamples);
    CHECK(full.interpolate(-3.3f) == compact.interpolate(-3.3f));
    // Past the compact capacities: at most 177 bins from the first, at most 16 lags.
    compact.configure(audio::SpectralBand{1024, 10, 400}, 40);
    CHECK(compact.maxLag() == audio::kCompactLagSamples);
    full.configure(audio::SpectralBand{1024, 10, 400}, 40);
    CHECK(full.maxLag() == 40);
    CHECK(sizeof(Compact) < sizeof(audio::GccPhat) / 2);
}

namespace {

struct PairCase {
    double delay;  // d_a - d_b [samples]
    doa_test::Source source;
    double snrDb;
};

/// A 2-mic pair 0.2 m apart (9.33 samples at 16 kHz): the pair delay after 2 s of audio.
float measurePairDelay(const PairCase& c, std::uint64_t seed) {
    audio::BearingConfig cfg;
    cfg.micCount = 2;
    cfg.mics[0] = {0.1f, 0.0f};
    cfg.mics[1] = {-0.1f, 0.0f};
    audio::BearingEstimator est(cfg);
    REQUIRE(est.valid());
    Lcg rng{seed};
    const auto s = doa_test::makeSource(c.source, 1u << 15, 16000.0, rng);
    const auto ch = doa_test::delayed(s, {0.5 * c.delay, -0.5 * c.delay});
    const auto x = doa_test::interleave(ch, c.snrDb, 0.1, rng);
    est.process(x.data(), static_cast<int>(x.size() / 2), 2);
    REQUIRE(est.estimate().updates == 16);
    return est.pairDelaySamples(0);
}

}  // namespace

TEST_CASE("GCC-PHAT pair delay: exact fractional delays with independent noise, 20/10/0 dB") {
    // The pair can see at most 9.33 samples; the search covers |lag| <= 11 (ceil + 1).
    const double delays[] = {0.0, 0.37, -0.37, 2.5, -4.71, 7.25, -9.0, 9.33, -9.33, 10.3, -10.3};
    struct Level {
        double snrDb;
        double tolerance;
    };
    const Level levels[] = {{20.0, 0.05}, {10.0, 0.07}, {0.0, 0.2}};
    for (const auto source : {doa_test::Source::WhiteNoise, doa_test::Source::Clicks}) {
        for (const Level& level : levels) {
            double worst = 0.0;
            std::uint64_t seed = 1;
            for (double d : delays) {
                const float got = measurePairDelay({d, source, level.snrDb}, seed++);
                CAPTURE(d);
                CAPTURE(level.snrDb);
                CAPTURE(static_cast<int>(source));
                CHECK(std::fabs(got - d) < level.tolerance);
                worst = std::max(worst, std::fabs(got - d));
            }
            const std::string name = source == doa_test::Source::WhiteNoise ? "white noise" : "clicks";
            MESSAGE(name << " at " << level.snrDb << " dB: worst delay error " << worst << " samples");
        }
    }
}
