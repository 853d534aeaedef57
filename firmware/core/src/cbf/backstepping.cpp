// SPDX-License-Identifier: MIT
#include "earshot/cbf/backstepping.hpp"

#include "earshot/math/trig.hpp"

namespace earshot::cbf {

BarrierEvaluation evaluate(const BarrierGeometry& g, const UnicycleState& state, float cosTheta, float sinTheta,
                           float c1, float c2) {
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

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta, float sinTheta,
                           float c1, float c2) {
    return evaluate(geometryOf(barrier, state.position()), state, cosTheta, sinTheta, c1, c2);
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1, float c2) {
    const math::SinCos sc = math::sinCos(state.theta);
    return evaluate(barrier, state, sc.cos, sc.sin, c1, c2);
}

}  // namespace earshot::cbf
