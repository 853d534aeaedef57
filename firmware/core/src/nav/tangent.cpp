// SPDX-License-Identifier: MIT
#include "earshot/nav/tangent.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::nav {

bool tangent(const Vec2f& ci, float ri, int si, const Vec2f& cj, float rj, int sj, Tangent& out) {
    const Vec2f d = cj - ci;
    const float l = d.norm();
    if (!(l > 1e-6f)) {
        return false;
    }
    // With n_i the normal at departure and u = si perp(n_i) the direction of travel, the
    // tangent touches circle j at normal n_j = sigma n_i (sigma = si sj) and n_i . d = ri - sigma rj.
    const float sigma = si == sj ? 1.0f : -1.0f;
    const float delta = (ri - sigma * rj) / l;
    if (!(delta >= -1.0f && delta <= 1.0f)) {
        return false;
    }
    const Vec2f u = d / l;
    const float cosA = delta;
    const float sinA = (si > 0 ? -1.0f : 1.0f) * std::sqrt(1.0f - delta * delta);
    const Vec2f n(u.x() * cosA - u.y() * sinA, u.x() * sinA + u.y() * cosA);
    out.departNormal = n;
    out.arriveNormal = n * sigma;
    out.depart = ci + n * ri;
    out.arrive = cj + out.arriveNormal * rj;
    out.lengthM = (out.arrive - out.depart).norm();
    return true;
}

float turnAngle(const Vec2f& from, const Vec2f& to, int dir) {
    const float crossFt = from.x() * to.y() - from.y() * to.x();
    float a = math::atan2(dir > 0 ? crossFt : -crossFt, from.dot(to));
    a = a < 0.0f ? a + math::kTwoPi : a;
    // A turn a hair short of a full circle is rounding around no turn at all.
    return a > math::kTwoPi - 1e-3f ? 0.0f : a;
}

}  // namespace earshot::nav
