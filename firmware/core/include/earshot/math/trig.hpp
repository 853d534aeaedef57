// SPDX-License-Identifier: MIT
#pragma once
// The core's own single-precision sin, cos and atan2. glibc and newlib-nano differ by up to
// 1 ulp in sinf/cosf, which would break bit-exact host/MCU agreement; these use only
// + - * / and floor, which IEEE 754 makes identical on x86-64 SSE and the Cortex-M4F FPU
// (with -ffp-contract=off). Accuracy: about 2 ulp for |x| <= 1e4 (tested against double).
#include <cmath>

#include "earshot/math/scalar.hpp"

namespace earshot::math {

struct SinCos {
    float sin;
    float cos;
};

/// sin and cos of x [rad]. Non-finite x gives NaN for both.
[[nodiscard]] inline SinCos sinCos(float x) {
    if (!isFinite(x)) {
        return {NAN, NAN};
    }
    // Cody-Waite reduction by pi/2 with a three-part constant, exact for |k| < 2^12.
    constexpr float kTwoOverPi = 0.636619772367581343f;
    constexpr float kPio2Hi = 1.5703125f;  // 8 significant bits: k*hi is exact
    constexpr float kPio2Mid = 4.837512969970703125e-4f;
    constexpr float kPio2Lo = 7.54978995489188216e-8f;
    const float k = std::floor(x * kTwoOverPi + 0.5f);
    const float r = ((x - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;
    const float z = r * r;
    // Cephes minimax polynomials on [-pi/4, pi/4].
    const float s = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
    const float c =
        ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z * z - 0.5f * z + 1.0f;
    // Quadrant from k mod 4 (k is an exact integer-valued float).
    const float quarter = k - 4.0f * std::floor(k * 0.25f);
    const int quadrant = static_cast<int>(quarter);
    switch (quadrant) {
        case 0: return {s, c};
        case 1: return {c, -s};
        case 2: return {-s, -c};
        default: return {-c, s};
    }
}

[[nodiscard]] inline float sin(float x) { return sinCos(x).sin; }
[[nodiscard]] inline float cos(float x) { return sinCos(x).cos; }

/// atan(x) for any finite x, in (-pi/2, pi/2).
[[nodiscard]] inline float atan(float x) {
    const bool negative = x < 0.0f;
    float a = negative ? -x : x;
    float offset = 0.0f;
    constexpr float kTan3Pi8 = 2.414213562373095f;
    constexpr float kTanPi8 = 0.4142135623730950f;
    if (a > kTan3Pi8) {
        offset = kHalfPi;
        a = -1.0f / a;
    } else if (a > kTanPi8) {
        offset = 0.25f * kPi;
        a = (a - 1.0f) / (a + 1.0f);
    }
    const float z = a * a;
    const float p =
        (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z * a + a;
    const float result = offset + p;
    return negative ? -result : result;
}

/// atan2(y, x) in [-pi, pi]; atan2(0, 0) = 0. Non-finite input gives NaN.
[[nodiscard]] inline float atan2(float y, float x) {
    if (!isFinite(x) || !isFinite(y)) {
        return NAN;
    }
    if (x == 0.0f) {
        if (y > 0.0f) return kHalfPi;
        if (y < 0.0f) return -kHalfPi;
        return 0.0f;
    }
    const float base = atan(y / x);
    if (x > 0.0f) {
        return base;
    }
    return y >= 0.0f ? base + kPi : base - kPi;
}

}  // namespace earshot::math
