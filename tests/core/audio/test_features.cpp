// SPDX-License-Identifier: MIT
// Streaming building blocks against direct double-precision computations.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "audio_reference.hpp"
#include "earshot/audio/biquad.hpp"
#include "earshot/audio/delayed_hysteresis.hpp"
#include "earshot/audio/sliding_autocorr.hpp"
#include "earshot/audio/sliding_quantile.hpp"
#include "lcg.hpp"

namespace audio = earshot::audio;
using reference::medianOf;
using reference::rhoDirect;

using support::Lcg;

TEST_CASE("SlidingQuantile: rolling median and quantile equal a sort of the last window values") {
    for (int window : {1, 2, 7, 750}) {
        audio::SlidingQuantile<1024> q(window);
        Lcg rng{static_cast<std::uint64_t>(window)};
        std::vector<double> history;
        for (int i = 0; i < 3000; ++i) {
            // Values with many ties (quantised) and a slow drift, like frame RMS values.
            const float v = static_cast<float>(std::floor(rng.uniform() * 50.0) * 0.01 + 0.001 * (i / 100));
            q.push(v);
            history.push_back(static_cast<double>(v));
            const std::size_t n = std::min<std::size_t>(history.size(), static_cast<std::size_t>(window));
            std::vector<double> last(history.end() - static_cast<std::ptrdiff_t>(n), history.end());
            REQUIRE(q.size() == static_cast<int>(n));
            CHECK(static_cast<double>(q.median()) == doctest::Approx(medianOf(last)).epsilon(1e-6));
            std::sort(last.begin(), last.end());
            const std::size_t rank = static_cast<std::size_t>(0.2 * static_cast<double>(n - 1));
            CHECK(static_cast<double>(q.quantile(0.2f)) == doctest::Approx(last[rank]).epsilon(1e-6));
        }
    }
}

TEST_CASE("SlidingAutocorr: rho(tau) equals the direct double computation over long streams") {
    // A slowly drifting envelope with a 20 Hz pulse component, sampled at 250 Hz: positive values
    // with a large mean, the case where naive float sums lose precision.
    constexpr int kWindow = 250;
    constexpr int kMaxLag = 30;
    audio::SlidingAutocorr<512, 64> ac(kWindow, kMaxLag);
    Lcg rng{42};
    std::vector<double> history;
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const double pulse = (i % 12 < 3) ? 0.05 : 0.0;
        const double v = 0.3 + 0.1 * std::sin(0.001 * i) + pulse + 0.01 * rng.uniform();
        ac.push(static_cast<float>(v));
        history.push_back(static_cast<double>(static_cast<float>(v)));
        if (i % 97 == 0 || i < 300) {
            const std::size_t n = std::min<std::size_t>(history.size(), kWindow);
            std::vector<double> w(history.end() - static_cast<std::ptrdiff_t>(n), history.end());
            for (int tau = 1; tau <= kMaxLag; ++tau) {
                if (static_cast<int>(n) < tau + 2) {
                    continue;
                }
                const double err = std::fabs(static_cast<double>(ac.rho(tau)) - rhoDirect(w, tau));
                worst = std::max(worst, err);
            }
        }
    }
    MESSAGE("worst |rho - rho_double| = " << worst);
    CHECK(worst < 2e-4);
}

TEST_CASE("SlidingAutocorr: a flat window has rho 0, not NaN") {
    audio::SlidingAutocorr<64, 8> ac(32, 8);
    for (int i = 0; i < 100; ++i) {
        ac.push(0.25f);
    }
    for (int tau = 1; tau <= 8; ++tau) {
        CHECK(ac.rho(tau) == 0.0f);
    }
}

TEST_CASE("DelayedHysteresis: on/off delays are exact to the hop on step inputs") {
    audio::DelayedHysteresis gate(45, 100);  // 180 ms / 400 ms at 4 ms hops
    // On-condition from hop 10 on: ON exactly at hop 10 + 45 - 1.
    int onAt = -1;
    for (int hop = 0; hop < 200; ++hop) {
        const bool on = hop >= 10;
        if (gate.step(on, !on) != 0 && onAt < 0) {
            onAt = hop;
        }
    }
    CHECK(onAt == 54);
    // Off-condition from hop 200 on: OFF exactly at hop 200 + 100 - 1.
    int offAt = -1;
    for (int hop = 200; hop < 400; ++hop) {
        if (gate.step(false, true) == 0 && offAt < 0) {
            offAt = hop;
        }
    }
    CHECK(offAt == 299);
}

TEST_CASE("DelayedHysteresis: an interrupted condition restarts the delay, neither condition holds") {
    audio::DelayedHysteresis gate(5, 3);
    for (int i = 0; i < 4; ++i) {
        CHECK(gate.step(true, false) == 0);
    }
    CHECK(gate.step(false, false) == 0);  // interruption: run restarts
    for (int i = 0; i < 4; ++i) {
        CHECK(gate.step(true, false) == 0);
    }
    CHECK(gate.step(true, false) == 1);  // 5th consecutive
    for (int i = 0; i < 50; ++i) {
        CHECK(gate.step(false, false) == 1);  // hysteresis band: holds
    }
    CHECK(gate.step(false, true) == 1);
    CHECK(gate.step(false, true) == 1);
    CHECK(gate.step(false, true) == 0);
}

TEST_CASE("Biquad high-pass: rejects DC, passes high frequencies, matches a double recursion") {
    const float rate = 16000.0f;
    audio::Biquad hp = audio::Biquad::highPass(700.0f, rate);
    // Double-precision reference with the same (float) coefficients.
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    double maxErr = 0.0;
    double tailDc = 0.0;
    for (int i = 0; i < 4000; ++i) {
        const float x = 0.5f + 0.25f * std::sin(2.0f * 3.14159265f * 4000.0f * static_cast<float>(i) / rate);
        const float y = hp.step(x);
        const double yd = static_cast<double>(hp.b0) * static_cast<double>(x) + static_cast<double>(hp.b1) * x1 +
                          static_cast<double>(hp.b2) * x2 - static_cast<double>(hp.a1) * y1 -
                          static_cast<double>(hp.a2) * y2;
        x2 = x1;
        x1 = static_cast<double>(x);
        y2 = y1;
        y1 = yd;
        maxErr = std::max(maxErr, std::fabs(yd - static_cast<double>(y)));
        if (i >= 3000) {
            tailDc += static_cast<double>(y);
        }
    }
    CHECK(maxErr < 1e-5);
    CHECK(std::fabs(tailDc / 1000.0) < 1e-3);  // the 0.5 offset is gone
}
