// SPDX-License-Identifier: MIT
// The core's own float trig and scalar helpers against double-precision libm.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace m = earshot::math;

TEST_CASE("sinCos is within 2 ulp-ish of double sin/cos over -100..100") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> d(-100.0f, 100.0f);
    double maxErr = 0;
    for (int k = 0; k < 200000; ++k) {
        const float x = k < 1000 ? -3.2f + 0.0064f * float(k) : d(rng);
        const auto sc = m::sinCos(x);
        maxErr = std::max(
            {maxErr, std::fabs(double(sc.sin) - std::sin(double(x))), std::fabs(double(sc.cos) - std::cos(double(x)))});
    }
    MESSAGE("max |sinCos - libm double| = " << maxErr);
    CHECK(maxErr < 3e-7);
    CHECK(std::isnan(m::sinCos(NAN).sin));
    CHECK(std::isnan(m::sinCos(INFINITY).cos));
}

TEST_CASE("atan2 matches double atan2 in every quadrant and on the axes") {
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> d(-10.0f, 10.0f);
    double maxErr = 0;
    for (int k = 0; k < 200000; ++k) {
        const float y = d(rng), x = (k % 97 == 0) ? 0.0f : d(rng);
        maxErr = std::max(maxErr, std::fabs(double(m::atan2(y, x)) - std::atan2(double(y), double(x))));
    }
    MESSAGE("max |atan2 - libm double| = " << maxErr);
    CHECK(maxErr < 5e-7);
    CHECK(m::atan2(0.0f, 0.0f) == 0.0f);
    CHECK(m::atan2(1.0f, 0.0f) == doctest::Approx(M_PI / 2));
    CHECK(m::atan2(-1.0f, 0.0f) == doctest::Approx(-M_PI / 2));
    CHECK(m::atan2(0.0f, -1.0f) == doctest::Approx(M_PI));
    CHECK(m::atan2(1e-30f, 1e30f) == doctest::Approx(0.0));
    CHECK(std::isnan(m::atan2(NAN, 1.0f)));
}

TEST_CASE("wrapAngle maps into -pi..pi and keeps the angle") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> d(-1000.0f, 1000.0f);
    for (int k = 0; k < 100000; ++k) {
        const float a = d(rng);
        const float w = m::wrapAngle(a);
        REQUIRE(w >= -m::kPi);
        REQUIRE(w < m::kPi);
        // Same direction: compare through double sin/cos (tolerance grows with |a| in float).
        CHECK(std::fabs(std::remainder(double(w) - double(a), 2 * M_PI)) < 1e-4);
    }
    CHECK(m::wrapAngle(m::kPi) == doctest::Approx(-M_PI));
    CHECK(m::wrapAngle(-m::kPi) == doctest::Approx(-M_PI));
    CHECK(m::wrapAngle(0.0f) == 0.0f);
    CHECK(m::wrapAngle(3.0f * m::kPi) < m::kPi);
    CHECK(std::isnan(m::wrapAngle(NAN)));
}

TEST_CASE("isFinite and clampFinite") {
    CHECK(m::isFinite(1.0f));
    CHECK_FALSE(m::isFinite(NAN));
    CHECK_FALSE(m::isFinite(-INFINITY));
    CHECK(m::clampFinite(NAN, -1.0f, 1.0f) == -1.0f);
    CHECK(m::clampFinite(5.0f, -1.0f, 1.0f) == 1.0f);
    CHECK(m::clampFinite(0.25f, -1.0f, 1.0f) == 0.25f);
}
