// SPDX-License-Identifier: MIT
#pragma once
// Quadratic-form barriers h1 = (p - c)^T Q (p - c) - 1: circles and rotated ellipses (docs/math.md).
#include "earshot/cbf/barrier_geometry.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/math/types.hpp"

namespace earshot::cbf {

/// Shape of one barrier: h1(p) = (p - center)^T q (p - center) - 1, q symmetric positive definite.
struct QuadraticBarrier {
    Vec2f center = Vec2f::Zero();
    Mat2f q = Mat2f::Identity();
};

/// Circle of radius r [m]: Q = I / r^2. r must be > 0.
[[nodiscard]] QuadraticBarrier makeCircle(const Vec2f& center, float radius);

/// Ellipse with semi-axis `semiMajor` along direction phi [rad] and `semiMinor` across it:
/// Q = R(phi) diag(1/A^2, 1/B^2) R(phi)^T. Both semi-axes must be > 0.
[[nodiscard]] QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor, float phi);
/// The same with the direction given as math::sinCos(phi) (bit for bit the same Q).
[[nodiscard]] QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor,
                                           const math::SinCos& direction);

/// Geometry of a quadratic barrier; qRate is dQ/dt and qRateRate d2Q/dt2 at fixed p (the time
/// terms of a growing barrier).
[[nodiscard]] BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position, const Mat2f& qRate,
                                         const Mat2f& qRateRate);
/// The same for a static barrier (time terms zero).
[[nodiscard]] BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position);

/// The geometry of an ellipse (or circle: equal semi-axes, direction {0, 1}) whose semi-axes
/// both grow at `rate` [m/s]: bit for bit geometryOf(barrier, position, dQ * rate, d2Q * rate^2)
/// with dQ, d2Q from ellipseInflationDerivatives(semiMajor, semiMinor, direction), in plain
/// scalars (no matrix temporaries: a third of the cost on the MCU).
[[nodiscard]] BarrierGeometry geometryOfGrowing(const QuadraticBarrier& barrier, const Vec2f& position, float semiMajor,
                                                float semiMinor, const math::SinCos& direction, float rate);

/// dQ/d(delta) and d2Q/d(delta)2 for an ellipse (or circle: A = B) whose semi-axes both grow
/// with the inflation delta at unit rate: Q = R diag(1/A^2, 1/B^2) R^T.
void ellipseInflationDerivatives(float semiMajor, float semiMinor, float phi, Mat2f* dQ, Mat2f* d2Q);
/// The same with the direction given as math::sinCos(phi) (bit for bit the same matrices).
void ellipseInflationDerivatives(float semiMajor, float semiMinor, const math::SinCos& direction, Mat2f* dQ,
                                 Mat2f* d2Q);

}  // namespace earshot::cbf
