// SPDX-License-Identifier: MIT
#include "earshot/cbf/backstepping.hpp"

#include "earshot/math/trig.hpp"

namespace earshot::cbf {

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float cosTheta, float sinTheta,
                           float c1, float c2) {
    return evaluate(geometryOf(barrier, state.position()), state, cosTheta, sinTheta, c1, c2);
}

BarrierEvaluation evaluate(const QuadraticBarrier& barrier, const UnicycleState& state, float c1, float c2) {
    const math::SinCos sc = math::sinCos(state.theta);
    return evaluate(barrier, state, sc.cos, sc.sin, c1, c2);
}

}  // namespace earshot::cbf
