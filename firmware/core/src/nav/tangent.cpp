// SPDX-License-Identifier: MIT
#include "earshot/nav/tangent.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::nav {

float turnAngle(const Vec2f& from, const Vec2f& to, int dir) {
    const float crossFt = from.x() * to.y() - from.y() * to.x();
    float a = math::atan2(dir > 0 ? crossFt : -crossFt, from.dot(to));
    a = a < 0.0f ? a + math::kTwoPi : a;
    // A turn a hair short of a full circle is rounding around no turn at all.
    return a > math::kTwoPi - 1e-3f ? 0.0f : a;
}

}  // namespace earshot::nav
