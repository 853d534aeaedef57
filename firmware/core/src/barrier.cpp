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

BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position, const Mat2f& qRate,
                           const Mat2f& qRateRate) {
    const float dx = position.x() - barrier.center.x();
    const float dy = position.y() - barrier.center.y();
    const Mat2f& q = barrier.q;
    const float qdx = q(0, 0) * dx + q(0, 1) * dy;
    const float qdy = q(0, 1) * dx + q(1, 1) * dy;
    BarrierGeometry g;
    g.h1 = dx * qdx + dy * qdy - 1.0f;
    g.grad = Vec2f(2.0f * qdx, 2.0f * qdy);
    g.hxx = 2.0f * q(0, 0);
    g.hxy = 2.0f * q(0, 1);
    g.hyy = 2.0f * q(1, 1);
    const float rdx = qRate(0, 0) * dx + qRate(0, 1) * dy;
    const float rdy = qRate(0, 1) * dx + qRate(1, 1) * dy;
    g.h1Rate = dx * rdx + dy * rdy;
    g.gradRate = Vec2f(2.0f * rdx, 2.0f * rdy);
    g.h1RateRate = dx * (qRateRate(0, 0) * dx + qRateRate(0, 1) * dy) + dy * (qRateRate(0, 1) * dx + qRateRate(1, 1) * dy);
    return g;
}

BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position) {
    const float dx = position.x() - barrier.center.x();
    const float dy = position.y() - barrier.center.y();
    const Mat2f& q = barrier.q;
    const float qdx = q(0, 0) * dx + q(0, 1) * dy;
    const float qdy = q(0, 1) * dx + q(1, 1) * dy;
    BarrierGeometry g;
    g.h1 = dx * qdx + dy * qdy - 1.0f;
    g.grad = Vec2f(2.0f * qdx, 2.0f * qdy);
    g.hxx = 2.0f * q(0, 0);
    g.hxy = 2.0f * q(0, 1);
    g.hyy = 2.0f * q(1, 1);
    return g;
}

void ellipseInflationDerivatives(float semiMajor, float semiMinor, float phi, Mat2f* dQ, Mat2f* d2Q) {
    // d/dA (1/A^2) = -2/A^3 and d2/dA2 (1/A^2) = 6/A^4, both semi-axes moving with delta.
    const math::SinCos r = math::sinCos(phi);
    const float cc = r.cos * r.cos;
    const float ss = r.sin * r.sin;
    const float cs = r.cos * r.sin;
    auto rotated = [&](float along, float across, Mat2f* out) {
        const float off = cs * (along - across);
        *out << cc * along + ss * across, off, off, ss * along + cc * across;
    };
    const float a3 = semiMajor * semiMajor * semiMajor;
    const float b3 = semiMinor * semiMinor * semiMinor;
    rotated(-2.0f / a3, -2.0f / b3, dQ);
    rotated(6.0f / (a3 * semiMajor), 6.0f / (b3 * semiMinor), d2Q);
}

BarrierGeometry geometryOf(const SegmentBarrier& segment, const Vec2f& position) {
    const float ex = segment.b.x() - segment.a.x();
    const float ey = segment.b.y() - segment.a.y();
    const float len2 = ex * ex + ey * ey;
    const float px = position.x() - segment.a.x();
    const float py = position.y() - segment.a.y();
    // Closest point a + s (b - a), s clamped to [0, 1]; beside the segment the distance has no
    // curvature along it, beyond the ends it is a circle's.
    float s = len2 > 0.0f ? (px * ex + py * ey) / len2 : 0.0f;
    const bool beside = s > 0.0f && s < 1.0f;
    s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
    const float dx = px - s * ex;
    const float dy = py - s * ey;
    const float inv = 1.0f / (segment.clearanceM * segment.clearanceM);
    BarrierGeometry g;
    g.h1 = (dx * dx + dy * dy) * inv - 1.0f;
    g.grad = Vec2f(2.0f * dx * inv, 2.0f * dy * inv);
    if (beside) {
        const float ux2 = ex * ex / len2;
        const float uy2 = ey * ey / len2;
        const float uxy = ex * ey / len2;
        g.hxx = 2.0f * inv * (1.0f - ux2);
        g.hxy = -2.0f * inv * uxy;
        g.hyy = 2.0f * inv * (1.0f - uy2);
    } else {
        g.hxx = 2.0f * inv;
        g.hxy = 0.0f;
        g.hyy = 2.0f * inv;
    }
    return g;
}

BarrierEvaluation evaluate(const BarrierGeometry& g, const UnicycleState& state, float cosTheta, float sinTheta,
                           float c1, float c2) {
    const float gradAlong = g.grad.x() * cosTheta + g.grad.y() * sinTheta;
    const float gradAcross = -g.grad.x() * sinTheta + g.grad.y() * cosTheta;
    // e^T H e: the curvature of h1 along the heading.
    const float curvature =
        g.hxx * cosTheta * cosTheta + 2.0f * g.hxy * sinTheta * cosTheta + g.hyy * sinTheta * sinTheta;
    const float rateAlong = g.gradRate.x() * cosTheta + g.gradRate.y() * sinTheta;
    const float v = state.v;
    BarrierEvaluation out;
    out.h1 = g.h1;
    out.gradH1 = g.grad;
    out.lfH1 = v * gradAlong + g.h1Rate;
    out.h2 = c1 * g.h1 + out.lfH1;
    out.lfH2 = v * c1 * gradAlong + v * v * curvature + c1 * g.h1Rate + 2.0f * v * rateAlong + g.h1RateRate;
    out.lgH2 = Vec2f(gradAlong, v * gradAcross);
    out.rhs = -out.lfH2 - c2 * out.h2;
    return out;
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta,
                           float sinTheta, float c1, float c2) {
    return evaluate(geometryOf(barrier, state.position()), state, cosTheta, sinTheta, c1, c2);
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1, float c2) {
    const math::SinCos sc = math::sinCos(state.theta);
    return evaluate(barrier, state, sc.cos, sc.sin, c1, c2);
}

}  // namespace earshot::cbf
