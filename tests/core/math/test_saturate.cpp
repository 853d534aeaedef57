// SPDX-License-Identifier: MIT
// math::saturatingAdd: counters stop at UINT32_MAX instead of wrapping, against a 64-bit oracle.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>

#include "earshot/math/saturate.hpp"

namespace m = earshot::math;

TEST_CASE("saturatingAdd: +1 by default, stops at UINT32_MAX") {
    std::uint32_t c = 0;
    m::saturatingAdd(c);
    CHECK(c == 1u);
    c = UINT32_MAX - 1u;
    m::saturatingAdd(c);
    CHECK(c == UINT32_MAX);
    m::saturatingAdd(c);
    CHECK(c == UINT32_MAX);
    m::saturatingAdd(c, 0u);
    CHECK(c == UINT32_MAX);
    c = 5u;
    m::saturatingAdd(c, 0u);
    CHECK(c == 5u);
    c = 1u;
    m::saturatingAdd(c, UINT32_MAX);
    CHECK(c == UINT32_MAX);
    c = 0u;
    m::saturatingAdd(c, UINT32_MAX);
    CHECK(c == UINT32_MAX);
}

TEST_CASE("saturatingAdd equals min(counter + by, UINT32_MAX) computed in 64 bits") {
    std::mt19937_64 rng(23);
    std::uniform_int_distribution<std::uint32_t> any(0u, UINT32_MAX);
    std::uniform_int_distribution<std::uint32_t> nearTop(UINT32_MAX - 1000u, UINT32_MAX);
    std::uniform_int_distribution<std::uint32_t> smallBy(0u, 2000u);
    for (int k = 0; k < 300000; ++k) {
        const std::uint32_t counter = k % 3 == 0 ? any(rng) : nearTop(rng);
        const std::uint32_t by = k % 2 == 0 ? any(rng) : smallBy(rng);
        std::uint32_t c = counter;
        m::saturatingAdd(c, by);
        const std::uint64_t want = std::min<std::uint64_t>(std::uint64_t{counter} + by, UINT32_MAX);
        REQUIRE(c == want);
    }
}
