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
/// Inline: the filter evaluates every barrier of every assembly, and the result then stays in
/// registers instead of travelling through memory.
[[nodiscard]] [[gnu::always_inline]] inline BarrierEvaluation evaluate(const BarrierGeometry& g,
                                                                       const UnicycleState& state, float cosTheta,
                                                                       float sinTheta, float c1, float c2) {
    const float gradAlong = g.grad.x() * cosTheta + g.grad.y() * sinTheta;
    const float gradAcross = -g.grad.x() * sinTheta + g.grad.y() * cosTheta;
    // e^T H e: the curvature of h1 along the heading.
    const float curvature =
        g.hxx * cosTheta * cosTheta + 2.0f * g.hxy * sinTheta * cosTheta + g.hyy * sinTheta * sinTheta;
    const float rateAlong = g.gradRate.x() * cosTheta + g.gradRate.y() * sinTheta;
    const float v = state.v;
    // Built in one aggregate (no zero-initialised members to overwrite: Eigen's Zero() is a call
    // at -Os on the MCU).
    const float lfH1 = v * gradAlong + g.h1Rate;
    const float h2 = c1 * g.h1 + lfH1;
    const float lfH2 = v * c1 * gradAlong + v * v * curvature + c1 * g.h1Rate + 2.0f * v * rateAlong + g.h1RateRate;
    return BarrierEvaluation{g.h1, g.grad, lfH1, h2, lfH2, Vec2f(gradAlong, v * gradAcross), -lfH2 - c2 * h2};
}

/// Evaluates h1, h2 and the CBF constraint row for a unicycle state (Appendix A of the paper,
/// for any symmetric Q). cosTheta/sinTheta are passed in so that many barriers share one sin/cos.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta,
                                         float sinTheta, float c1, float c2);

/// Convenience overload computing cos/sin of the state heading itself.
[[nodiscard]] BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1,
                                         float c2);

}  // namespace earshot::cbf
