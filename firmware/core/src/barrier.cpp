// SPDX-License-Identifier: MIT
#include "earshot/cbf/barrier.hpp"

#include "earshot/math/trig.hpp"

namespace earshot::cbf {

QuadraticBarrier makeCircle(const Vec2f& center, float radius) {
    QuadraticBarrier b;
    b.center = center;
    const float inv = 1.0f / (radius * radius);
    b.q << inv, 0.0f, 0.0f, inv;
    return b;
}

QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor, float phi) {
    const math::SinCos r = math::sinCos(phi);
    const float ia = 1.0f / (semiMajor * semiMajor);
    const float ib = 1.0f / (semiMinor * semiMinor);
    // R diag(ia, ib) R^T written out, so Q is exactly symmetric.
    const float cc = r.cos * r.cos;
    const float ss = r.sin * r.sin;
    const float cs = r.cos * r.sin;
    QuadraticBarrier b;
    b.center = center;
    const float off = cs * (ia - ib);
    b.q << cc * ia + ss * ib, off, off, ss * ia + cc * ib;
    return b;
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta,
                           float sinTheta, float c1, float c2) {
    const float dx = state.x - barrier.center.x();
    const float dy = state.y - barrier.center.y();
    const float qxx = barrier.q(0, 0);
    const float qxy = barrier.q(0, 1);
    const float qyy = barrier.q(1, 1);

    // Q d, its quadratic form, and the directional terms along e = [cos, sin] and e_perp.
    const float qdx = qxx * dx + qxy * dy;
    const float qdy = qxy * dx + qyy * dy;
    BarrierEvaluation out;
    out.h1 = dx * qdx + dy * qdy - 1.0f;
    out.gradH1 = Vec2f(2.0f * qdx, 2.0f * qdy);
    const float gradAlong = out.gradH1.x() * cosTheta + out.gradH1.y() * sinTheta;
    const float gradAcross = -out.gradH1.x() * sinTheta + out.gradH1.y() * cosTheta;
    // e^T (2Q) e: the curvature of h1 along the heading.
    const float curvature =
        2.0f * (qxx * cosTheta * cosTheta + 2.0f * qxy * sinTheta * cosTheta + qyy * sinTheta * sinTheta);

    const float v = state.v;
    out.lfH1 = v * gradAlong;
    out.h2 = c1 * out.h1 + out.lfH1;
    out.lfH2 = v * c1 * gradAlong + v * v * curvature;
    out.lgH2 = Vec2f(gradAlong, v * gradAcross);
    out.rhs = -out.lfH2 - c2 * out.h2;
    return out;
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1, float c2) {
    const math::SinCos sc = math::sinCos(state.theta);
    return evaluate(barrier, state, sc.cos, sc.sin, c1, c2);
}

}  // namespace earshot::cbf
