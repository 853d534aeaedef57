// SPDX-License-Identifier: MIT
#pragma once
// Checks of config values; each clears valid when it replaces a value.
#include "earshot/math/scalar.hpp"

namespace earshot::audio::detail {

// Inline: out of line they cost the Robust constructor (the firmware's deepest stack path) 16 B.
/// A finite value, else the fallback.
[[nodiscard]] inline float finiteOr(float value, float fallback, bool& valid) {
    if (math::isFinite(value)) {
        return value;
    }
    valid = false;
    return fallback;
}
/// n clamped to [lo, hi].
[[nodiscard]] inline int clampCount(int n, int lo, int hi, bool& valid) {
    if (n < lo || n > hi) {
        valid = false;
        return n < lo ? lo : hi;
    }
    return n;
}

}  // namespace earshot::audio::detail
