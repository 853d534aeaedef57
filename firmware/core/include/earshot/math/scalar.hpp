// SPDX-License-Identifier: MIT
#pragma once
// Scalar helpers: constants, angle wrapping, finiteness and NaN-aware clamps.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "earshot/math/types.hpp"

namespace earshot::math {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kTwoPi = 6.28318530717958647692f;
inline constexpr float kHalfPi = 1.57079632679489661923f;

/// True when x is neither NaN nor infinite. Bit test, so it stays correct under any FP flags.
[[nodiscard]] inline bool isFinite(float x) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    return (bits & 0x7f800000u) != 0x7f800000u;
}

[[nodiscard]] inline bool isFinite(const Vec2f& v) { return isFinite(v.x()) && isFinite(v.y()); }

[[nodiscard]] inline bool isFinite(const UnicycleState& s) {
    return isFinite(s.x) && isFinite(s.y) && isFinite(s.v) && isFinite(s.theta);
}

/// Wraps an angle to [-pi, pi). A non-finite input returns NaN (callers check finiteness first).
[[nodiscard]] inline float wrapAngle(float angle) {
    if (!isFinite(angle)) {
        return NAN;
    }
    float shifted = angle + kPi;
    shifted -= kTwoPi * std::floor(shifted / kTwoPi);
    // Rounding can land exactly on 2*pi or a hair below zero; fold both back in.
    if (shifted >= kTwoPi) {
        shifted -= kTwoPi;
    }
    if (shifted < 0.0f) {
        shifted = 0.0f;
    }
    return shifted - kPi;
}

/// e^(-x) for x >= 0 from + - x / only, so host and MCU agree bit for bit (libm's expf differs
/// between C libraries): the argument is halved to <= 1/8, where the (2, 2) Pade approximant
/// is within 5e-8 relative, then squared back (each squaring doubles the relative error: within
/// 1e-6 absolute everywhere, 2e-5 relative up to x = 5). NaN or x < 0 returns 1; x > 88 returns 0.
[[nodiscard]] inline float expNeg(float x) {
    if (!(x > 0.0f)) {
        return 1.0f;
    }
    if (x > 88.0f) {
        return 0.0f;
    }
    int halvings = 0;
    while (x > 0.125f && halvings < 16) {
        x *= 0.5f;
        ++halvings;
    }
    const float x2 = x * x;
    float y = (12.0f - 6.0f * x + x2) / (12.0f + 6.0f * x + x2);
    for (int i = 0; i < halvings; ++i) {
        y *= y;
    }
    return y;
}

/// Clamp that maps NaN to the lower bound, so a NaN can never pass through a saturation.
[[nodiscard]] inline float clampFinite(float x, float lo, float hi) {
    if (!(x >= lo)) {
        return lo;  // also catches NaN
    }
    return x > hi ? hi : x;
}

}  // namespace earshot::math
