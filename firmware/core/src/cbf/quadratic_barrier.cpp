// SPDX-License-Identifier: MIT
#include "earshot/cbf/quadratic_barrier.hpp"

#include "earshot/math/trig.hpp"

namespace earshot::cbf {
QuadraticBarrier makeCircle(const Vec2f& center, float radius) {
    QuadraticBarrier b;
    b.center = center;
    const float inv = 1.0f / (radius * radius);
    b.q(0, 0) = inv;
    b.q(0, 1) = 0.0f;
    b.q(1, 0) = 0.0f;
    b.q(1, 1) = inv;
    return b;
}

QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor, float phi) {
    return makeEllipse(center, semiMajor, semiMinor, math::sinCos(phi));
}

QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor, const math::SinCos& r) {
    const float ia = 1.0f / (semiMajor * semiMajor);
    const float ib = 1.0f / (semiMinor * semiMinor);
    // R diag(ia, ib) R^T written out, so Q is exactly symmetric.
    const float cc = r.cos * r.cos;
    const float ss = r.sin * r.sin;
    const float cs = r.cos * r.sin;
    QuadraticBarrier b;
    b.center = center;
    const float off = cs * (ia - ib);
    b.q(0, 0) = cc * ia + ss * ib;
    b.q(0, 1) = off;
    b.q(1, 0) = off;
    b.q(1, 1) = ss * ia + cc * ib;
    return b;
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

BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position, const Mat2f& qRate,
                           const Mat2f& qRateRate) {
    const float dx = position.x() - barrier.center.x();
    const float dy = position.y() - barrier.center.y();
    BarrierGeometry g = geometryOf(barrier, position);
    const float rdx = qRate(0, 0) * dx + qRate(0, 1) * dy;
    const float rdy = qRate(0, 1) * dx + qRate(1, 1) * dy;
    g.h1Rate = dx * rdx + dy * rdy;
    g.gradRate = Vec2f(2.0f * rdx, 2.0f * rdy);
    g.h1RateRate =
        dx * (qRateRate(0, 0) * dx + qRateRate(0, 1) * dy) + dy * (qRateRate(0, 1) * dx + qRateRate(1, 1) * dy);
    return g;
}

void ellipseInflationDerivatives(float semiMajor, float semiMinor, float phi, Mat2f* dQ, Mat2f* d2Q) {
    ellipseInflationDerivatives(semiMajor, semiMinor, math::sinCos(phi), dQ, d2Q);
}

void ellipseInflationDerivatives(float semiMajor, float semiMinor, const math::SinCos& r, Mat2f* dQ, Mat2f* d2Q) {
    // d/dA (1/A^2) = -2/A^3 and d2/dA2 (1/A^2) = 6/A^4, both semi-axes moving with delta.
    const float cc = r.cos * r.cos;
    const float ss = r.sin * r.sin;
    const float cs = r.cos * r.sin;
    auto rotated = [&](float along, float across, Mat2f* out) {
        const float off = cs * (along - across);
        (*out)(0, 0) = cc * along + ss * across;
        (*out)(0, 1) = off;
        (*out)(1, 0) = off;
        (*out)(1, 1) = ss * along + cc * across;
    };
    const float a3 = semiMajor * semiMajor * semiMajor;
    const float b3 = semiMinor * semiMinor * semiMinor;
    rotated(-2.0f / a3, -2.0f / b3, dQ);
    rotated(6.0f / (a3 * semiMajor), 6.0f / (b3 * semiMinor), d2Q);
}

}  // namespace earshot::cbf
