// SPDX-License-Identifier: MIT
// RealFft and the unit-circle table against direct double-precision DFTs and std::cos/sin.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

#include "earshot/audio/fft.hpp"
#include "earshot/audio/unit_circle.hpp"
#include "lcg.hpp"

namespace audio = earshot::audio;
using support::Lcg;

namespace {

constexpr double kTwoPi = 6.283185307179586;

/// X_k = sum_n x_n e^{-2 pi i k n / N} for k = 0..N/2, in double.
std::vector<std::complex<double>> dftReal(const std::vector<float>& x) {
    const std::size_t n = x.size();
    std::vector<std::complex<double>> out(n / 2 + 1);
    for (std::size_t k = 0; k <= n / 2; ++k) {
        std::complex<double> acc = 0.0;
        for (std::size_t t = 0; t < n; ++t) {
            const double a = -kTwoPi * static_cast<double>((k * t) % n) / static_cast<double>(n);
            acc += static_cast<double>(x[t]) * std::complex<double>(std::cos(a), std::sin(a));
        }
        out[k] = acc;
    }
    return out;
}

/// The bin k of a packed spectrum.
std::complex<double> packedBin(const std::vector<float>& p, std::size_t k) {
    const std::size_t n = p.size();
    if (k == 0) return {p[0], 0.0};
    if (k == n / 2) return {p[1], 0.0};
    return {p[2 * k], p[2 * k + 1]};
}

std::vector<float> randomSignal(std::size_t n, std::uint64_t seed) {
    Lcg rng{seed};
    std::vector<float> x(n);
    for (auto& v : x) v = static_cast<float>(2.0 * rng.uniform() - 1.0);
    return x;
}

}  // namespace

TEST_CASE("unit circle table: cos and sin of 2 pi k / 1024 to float rounding, any k") {
    double worst = 0.0;
    for (int k = -2048; k <= 2048; ++k) {
        const double a = kTwoPi * k / 1024.0;
        worst = std::max(worst, std::fabs(static_cast<double>(audio::cosTurn(k)) - std::cos(a)));
        worst = std::max(worst, std::fabs(static_cast<double>(audio::sinTurn(k)) - std::sin(a)));
    }
    MESSAGE("worst table error " << worst);
    CHECK(worst < 6.0e-8);  // half an ulp of 1.0f
}

TEST_CASE("RealFft: forward equals the double DFT for sizes 8..1024") {
    for (int n = audio::kMinFftSize; n <= audio::kMaxFftSize; n *= 2) {
        audio::RealFft fft;
        REQUIRE(fft.setSize(n));
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            auto x = randomSignal(static_cast<std::size_t>(n), seed * 100 + static_cast<std::uint64_t>(n));
            const auto ref = dftReal(x);
            fft.forward(x.data());
            double err2 = 0.0;
            double ref2 = 0.0;
            double worst = 0.0;
            for (std::size_t k = 0; k <= static_cast<std::size_t>(n / 2); ++k) {
                const double e = std::abs(packedBin(x, k) - ref[k]);
                err2 += e * e;
                ref2 += std::norm(ref[k]);
                worst = std::max(worst, e);
            }
            const double rms = std::sqrt(ref2 / (n / 2 + 1));
            CAPTURE(n);
            CAPTURE(seed);
            // Float rounding grows like log2(N) ulps of the typical bin.
            CHECK(std::sqrt(err2 / ref2) < 2.0e-7 * std::log2(static_cast<double>(n)));
            CHECK(worst < 1.5e-6 * std::log2(static_cast<double>(n)) * rms);
        }
    }
}

TEST_CASE("RealFft: inverse equals the double inverse DFT and undoes forward") {
    for (int n = audio::kMinFftSize; n <= audio::kMaxFftSize; n *= 2) {
        audio::RealFft fft(n);
        REQUIRE(fft.size() == n);
        // A random packed spectrum (X_0 and X_{N/2} real): the inverse against the double formula.
        auto spec = randomSignal(static_cast<std::size_t>(n), 7u + static_cast<std::uint64_t>(n));
        std::vector<double> ref(static_cast<std::size_t>(n));
        double ref2 = 0.0;
        for (int t = 0; t < n; ++t) {
            double acc = spec[0] + ((t % 2 == 0) ? 1.0 : -1.0) * spec[1];
            for (int k = 1; k < n / 2; ++k) {
                const double a = kTwoPi * static_cast<double>((static_cast<long>(k) * t) % n) / n;
                acc += 2.0 * (spec[2 * k] * std::cos(a) - spec[2 * k + 1] * std::sin(a));
            }
            ref[static_cast<std::size_t>(t)] = acc / n;
            ref2 += ref[static_cast<std::size_t>(t)] * ref[static_cast<std::size_t>(t)];
        }
        fft.inverse(spec.data());
        double err2 = 0.0;
        for (int t = 0; t < n; ++t) {
            const double e = spec[static_cast<std::size_t>(t)] - ref[static_cast<std::size_t>(t)];
            err2 += e * e;
        }
        CAPTURE(n);
        CHECK(std::sqrt(err2 / ref2) < 2.0e-7 * std::log2(static_cast<double>(n)));

        // Round trip.
        const auto x = randomSignal(static_cast<std::size_t>(n), 99u + static_cast<std::uint64_t>(n));
        auto y = x;
        fft.forward(y.data());
        fft.inverse(y.data());
        double worst = 0.0;
        for (std::size_t t = 0; t < x.size(); ++t) {
            worst = std::max(worst, std::fabs(static_cast<double>(y[t]) - x[t]));
        }
        CHECK(worst < 1.0e-6 * std::log2(static_cast<double>(n)));
    }
}

TEST_CASE("RealFft: setSize accepts only powers of two in [8, 1024]") {
    audio::RealFft fft;
    CHECK(fft.size() == 1024);
    for (int bad : {-8, 0, 1, 2, 4, 6, 12, 100, 2048, 1023}) {
        CHECK_FALSE(fft.setSize(bad));
        CHECK(fft.size() == 1024);
    }
    CHECK(fft.setSize(8));
    CHECK(fft.size() == 8);
    const audio::RealFft fallback(3);
    CHECK(fallback.size() == 1024);
}
