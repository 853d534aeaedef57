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
    float lfH1 = 0.0f;             ///< v * gradH1 . [cos, sin]
    float h2 = 0.0f;               ///< c1 h1 + Lf h1
    float lfH2 = 0.0f;             ///< drift term of dh2/dt
    Vec2f lgH2 = Vec2f::Zero();    ///< [dh2/dv, dh2/dtheta]: input gains of dh2/dt
    float rhs = 0.0f;              ///< constraint row: lgH2 . [a, omega] >= rhs = -lfH2 - c2 h2
};

/// Evaluates h1, h2 and the CBF constraint row for a unicycle state (Appendix A of the paper,
/// for any symmetric Q). cosTheta/sinTheta are passed in so that many barriers share one sin/cos.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state,
                                         float cosTheta, float sinTheta, float c1, float c2);

/// Convenience overload computing cos/sin of the state heading itself.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state,
                                         float c1, float c2);

}  // namespace earshot::cbf
