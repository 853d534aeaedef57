// SPDX-License-Identifier: MIT
#include "earshot/cbf/quadratic_barrier.hpp"

#include "earshot/math/trig.hpp"

namespace earshot::cbf {
QuadraticBarrier makeCircle(const Vec2f& center, float radius) {
    const float inv = 1.0f / (radius * radius);
    Mat2f q;  // every entry written: no identity to overwrite
    q(0, 0) = inv;
    q(0, 1) = 0.0f;
    q(1, 0) = 0.0f;
    q(1, 1) = inv;
    return QuadraticBarrier{center, q};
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
    const float off = cs * (ia - ib);
    Mat2f q;
    q(0, 0) = cc * ia + ss * ib;
    q(0, 1) = off;
    q(1, 0) = off;
    q(1, 1) = ss * ia + cc * ib;
    return QuadraticBarrier{center, q};
}

BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position) {
    const float dx = position.x() - barrier.center.x();
    const float dy = position.y() - barrier.center.y();
    const Mat2f& q = barrier.q;
    const float qdx = q(0, 0) * dx + q(0, 1) * dy;
    const float qdy = q(0, 1) * dx + q(1, 1) * dy;
    return BarrierGeometry{dx * qdx + dy * qdy - 1.0f,
                           Vec2f(2.0f * qdx, 2.0f * qdy),
                           2.0f * q(0, 0),
                           2.0f * q(0, 1),
                           2.0f * q(1, 1),
                           0.0f,
                           Vec2f(0.0f, 0.0f),
                           0.0f};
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

BarrierGeometry geometryOfGrowing(const QuadraticBarrier& barrier, const Vec2f& position, float semiMajor,
                                  float semiMinor, const math::SinCos& r, float rate) {
    // ellipseInflationDerivatives, the scaling by rate and rate^2, and geometryOf's time terms,
    // operation for operation (the results are bit-identical; the unit tests compare them).
    const float cc = r.cos * r.cos;
    const float ss = r.sin * r.sin;
    const float cs = r.cos * r.sin;
    const float a3 = semiMajor * semiMajor * semiMajor;
    const float b3 = semiMinor * semiMinor * semiMinor;
    const float along1 = -2.0f / a3;
    const float across1 = -2.0f / b3;
    const float along2 = 6.0f / (a3 * semiMajor);
    const float across2 = 6.0f / (b3 * semiMinor);
    const float rate2 = rate * rate;
    const float r00 = (cc * along1 + ss * across1) * rate;
    const float r01 = (cs * (along1 - across1)) * rate;
    const float r11 = (ss * along1 + cc * across1) * rate;
    const float s00 = (cc * along2 + ss * across2) * rate2;
    const float s01 = (cs * (along2 - across2)) * rate2;
    const float s11 = (ss * along2 + cc * across2) * rate2;
    const float dx = position.x() - barrier.center.x();
    const float dy = position.y() - barrier.center.y();
    BarrierGeometry g = geometryOf(barrier, position);
    const float rdx = r00 * dx + r01 * dy;
    const float rdy = r01 * dx + r11 * dy;
    g.h1Rate = dx * rdx + dy * rdy;
    g.gradRate = Vec2f(2.0f * rdx, 2.0f * rdy);
    g.h1RateRate = dx * (s00 * dx + s01 * dy) + dy * (s01 * dx + s11 * dy);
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
