// SPDX-License-Identifier: MIT
#pragma once
// Quadratic-form barriers h1 = (p - c)^T Q (p - c) - 1, backstepped for the augmented unicycle
// (state [x, y, v, theta], input [a, omega]) to h2 = c1 h1 + Lf h1. See docs/math.md.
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
[[nodiscard]] QuadraticBarrier makeEllipse(const Vec2f& center, float semiMajor, float semiMinor,
                                           float phi);

/// Everything the filter needs from one barrier at one state.
struct BarrierEvaluation {
    float h1 = 0.0f;               ///< (p-c)^T Q (p-c) - 1; >= 0 is safe
    Vec2f gradH1 = Vec2f::Zero();  ///< dh1/dp = 2 Q (p - c)
    float lfH1 = 0.0f;             ///< dh1/dt along the drift: v gradH1 . [cos, sin] + h1Rate
    float h2 = 0.0f;               ///< c1 h1 + Lf h1
    float lfH2 = 0.0f;             ///< drift term of dh2/dt
    Vec2f lgH2 = Vec2f::Zero();    ///< [dh2/dv, dh2/dtheta]: input gains of dh2/dt
    float rhs = 0.0f;              ///< constraint row: lgH2 . [a, omega] >= rhs = -lfH2 - c2 h2
};

/// A barrier's local second-order model at the robot's position, plus its time variation when
/// the barrier's size changes at a known rate (risk inflation, docs/math.md "time-varying"):
/// rate terms are the derivatives with respect to the inflation times its rate w.
struct BarrierGeometry {
    float h1 = 0.0f;
    Vec2f grad = Vec2f::Zero();   ///< dh1/dp
    float hxx = 0.0f;             ///< d2h1/dx2
    float hxy = 0.0f;             ///< d2h1/dxdy
    float hyy = 0.0f;             ///< d2h1/dy2
    float h1Rate = 0.0f;          ///< dh1/dt at fixed p (= dh1/ddelta * w)
    Vec2f gradRate = Vec2f::Zero();  ///< d(grad)/dt at fixed p
    float h1RateRate = 0.0f;      ///< d2h1/dt2 at fixed p (= d2h1/ddelta2 * w^2; ddelta/dt constant)
};

/// Geometry of a quadratic barrier; q (and semi-axis rates) give the time terms: qRate is
/// dQ/dt and qRateRate d2Q/dt2 at fixed p (zero for a static barrier).
[[nodiscard]] BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position,
                                         const Mat2f& qRate, const Mat2f& qRateRate);
[[nodiscard]] BarrierGeometry geometryOf(const QuadraticBarrier& barrier, const Vec2f& position);

/// dQ/d(delta) and d2Q/d(delta)2 for an ellipse (or circle: A = B) whose semi-axes both grow
/// with the inflation delta at unit rate: Q = R diag(1/A^2, 1/B^2) R^T.
void ellipseInflationDerivatives(float semiMajor, float semiMinor, float phi, Mat2f* dQ, Mat2f* d2Q);

/// A wall as a capsule: the segment a-b with a clearance radius. h1 = dist(p, ab)^2 / R^2 - 1.
/// h1 is C1 everywhere; its Hessian is 2(I - t t^T)/R^2 beside the segment (t its unit
/// direction) and 2I/R^2 beyond the end points. A degenerate segment (a == b) is a circle.
struct SegmentBarrier {
    Vec2f a = Vec2f::Zero();
    Vec2f b = Vec2f::Zero();
    float clearanceM = 0.1f;  ///< > 0
};

[[nodiscard]] BarrierGeometry geometryOf(const SegmentBarrier& segment, const Vec2f& position);

/// h2, Lf h2, Lg h2 and the constraint row from any barrier geometry, with the time terms:
///   h2    = c1 h1 + v g_along + h1Rate
///   Lf h2 = c1 v g_along + v^2 e^T H e + c1 h1Rate + 2 v gradRate . e + h1RateRate
/// (Lf here is the full drift of dh2/dt, time included). cosTheta/sinTheta of the heading.
[[nodiscard]] BarrierEvaluation evaluate(const BarrierGeometry& geometry, const UnicycleState& state,
                                         float cosTheta, float sinTheta, float c1, float c2);

/// Evaluates h1, h2 and the CBF constraint row for a unicycle state (Appendix A of the paper,
/// for any symmetric Q). cosTheta/sinTheta are passed in so that many barriers share one sin/cos.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state,
                                         float cosTheta, float sinTheta, float c1, float c2);

/// Convenience overload computing cos/sin of the state heading itself.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state,
                                         float c1, float c2);

}  // namespace earshot::cbf
