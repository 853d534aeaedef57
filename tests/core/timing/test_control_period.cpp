// SPDX-License-Identifier: MIT
// ControlPeriod and samplesArrivedBy: the one source of derived timing, against double and
// 128-bit integer oracles.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "earshot/timing/control_period.hpp"

using earshot::ControlPeriod;
using earshot::samplesArrivedBy;

namespace {

__extension__ typedef unsigned __int128 U128;

/// The correctly rounded float of us / 1e6: the quotient in double, then rounded to float (double
/// rounding is harmless here: 53 >= 2 * 24 + 2).
float secondsOracle(std::uint64_t us) { return static_cast<float>(static_cast<double>(us) / 1.0e6); }

std::uint64_t arrivedOracle(std::uint64_t timeUs, std::uint32_t rateHz) {
    return static_cast<std::uint64_t>(static_cast<U128>(timeUs) * rateHz / 1000000u);
}

}  // namespace

TEST_CASE("ControlPeriod: microseconds kept, 0 gives the default, constexpr") {
    static_assert(ControlPeriod().us() == 100000u);
    static_assert(ControlPeriod(0).us() == ControlPeriod::kDefaultUs);
    static_assert(ControlPeriod(20000).us() == 20000u);
    CHECK(ControlPeriod(100000).seconds() == 0.1f);
    CHECK(ControlPeriod(20000).seconds() == 0.02f);
    CHECK(ControlPeriod(1).us() == 1u);
    CHECK(ControlPeriod(0xffffffffu).us() == 0xffffffffu);
}

TEST_CASE("ControlPeriod::seconds is the correctly rounded us / 1e6 for every period up to 2^24 us") {
    // Exhaustive over 1 us .. 16.777216 s: float(us) is exact there and one float division is
    // correctly rounded.
    std::uint32_t mismatches = 0;
    std::uint32_t firstBad = 0;
    for (std::uint32_t us = 1; us <= (1u << 24); ++us) {
        if (ControlPeriod(us).seconds() != secondsOracle(us)) {
            firstBad = mismatches == 0 ? us : firstBad;
            ++mismatches;
        }
    }
    INFO("first mismatch at " << firstBad << " us");
    CHECK(mismatches == 0u);
}

TEST_CASE("ControlPeriod::seconds above 2^24 us: within one float ulp of the correctly rounded value") {
    // float(us) rounds before the division there (periods beyond 16 s), so the result may differ
    // from the correctly rounded quotient by one ulp, never more.
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::uint32_t> d((1u << 24) + 1u, 0xffffffffu);
    for (int k = 0; k < 200000; ++k) {
        const std::uint32_t us = k == 0 ? 0xffffffffu : d(rng);
        const float got = ControlPeriod(us).seconds();
        const float want = secondsOracle(us);
        CHECK((got == want || got == std::nextafter(want, 0.0f) || got == std::nextafter(want, 1.0e9f)));
    }
}

TEST_CASE("samplesArrivedBy is floor(t * rate / 1e6), as a 128-bit oracle computes it") {
    std::mt19937_64 rng(11);
    const std::uint32_t rates[] = {1u, 8000u, 16000u, 22050u, 44100u, 48000u, 96000u, 192000u, 1000000u, 0xffffffffu};
    for (const std::uint32_t rate : rates) {
        CAPTURE(rate);
        // The domain: t * rate fits in 64 bits (at 48 kHz, 12 years).
        const std::uint64_t maxT = UINT64_MAX / rate;
        std::uniform_int_distribution<std::uint64_t> wide(0, maxT);
        std::uniform_int_distribution<std::uint64_t> small(0, 100000000u < maxT ? 100000000u : maxT);
        for (int k = 0; k < 20000; ++k) {
            const std::uint64_t t = k % 2 == 0 ? wide(rng) : small(rng);
            REQUIRE(samplesArrivedBy(t, rate) == arrivedOracle(t, rate));
        }
        CHECK(samplesArrivedBy(maxT, rate) == arrivedOracle(maxT, rate));
        CHECK(samplesArrivedBy(0, rate) == 0u);
    }
    // Tick boundaries of the paper's period at 16 kHz: exactly 1600 samples per tick.
    for (std::uint64_t tick = 0; tick < 100000; ++tick) {
        REQUIRE(samplesArrivedBy(tick * 100000u, 16000u) == tick * 1600u);
    }
    // 44.1 kHz at 0.1 s: 4410 per tick; at 1/3 of a tick the floor.
    CHECK(samplesArrivedBy(33333, 44100) == 1469u);  // 1469.9853
    CHECK(samplesArrivedBy(1, 999999) == 0u);
    CHECK(samplesArrivedBy(1, 1000000) == 1u);
}
