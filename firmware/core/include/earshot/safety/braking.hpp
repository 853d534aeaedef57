// SPDX-License-Identifier: MIT
#pragma once
// The braking command: the safe output whenever the filter cannot be trusted (invalid input, no
// usable odometry, goal reached). Stops within one period if a_max allows, never reverses.
#include "earshot/math/scalar.hpp"
#include "earshot/math/types.hpp"

namespace earshot::safety {

/// u = (clamp(-v / dt, -aMax, aMax), 0); a non-finite speed (or dt <= 0) gives a = 0.
[[nodiscard]] inline Vec2f brakingCommand(float speedMps, float dtS, float aMax) {
    const float brake = math::isFinite(speedMps) && dtS > 0.0f ? -speedMps / dtS : 0.0f;
    return Vec2f(math::clampFinite(brake, -aMax, aMax), 0.0f);
}

}  // namespace earshot::safety
