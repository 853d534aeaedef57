// SPDX-License-Identifier: MIT
#pragma once
// Backstepping for the augmented unicycle (state [x, y, v, theta], input [a, omega]): from a
// barrier's geometry to h2 = c1 h1 + Lf h1 and the CBF constraint row (docs/math.md).
#include "earshot/cbf/barrier_geometry.hpp"
#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/math/types.hpp"

namespace earshot::cbf {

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

/// h2, Lf h2, Lg h2 and the constraint row from any barrier geometry, with the time terms:
///   h2    = c1 h1 + v g_along + h1Rate
///   Lf h2 = c1 v g_along + v^2 e^T H e + c1 h1Rate + 2 v gradRate . e + h1RateRate
/// (Lf here is the full drift of dh2/dt, time included). cosTheta/sinTheta of the heading.
[[nodiscard]] BarrierEvaluation evaluate(const BarrierGeometry& geometry, const UnicycleState& state, float cosTheta,
                                         float sinTheta, float c1, float c2);

/// Evaluates h1, h2 and the CBF constraint row for a unicycle state (Appendix A of the paper,
/// for any symmetric Q). cosTheta/sinTheta are passed in so that many barriers share one sin/cos.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta,
                                         float sinTheta, float c1, float c2);

/// Convenience overload computing cos/sin of the state heading itself.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1,
                                         float c2);

}  // namespace earshot::cbf
