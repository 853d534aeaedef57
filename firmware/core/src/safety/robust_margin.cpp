// SPDX-License-Identifier: MIT
#include "earshot/safety/robust_margin.hpp"

#include "earshot/math/scalar.hpp"

namespace earshot::safety {
namespace {

float nonNegative(float x) { return math::isFinite(x) && x > 0.0f ? x : 0.0f; }

}  // namespace

RobustMarginTerms robustMargin(const UncertaintyBounds& bounds, float vMaxMps, float vReverseMps, float aMax,
                               float omegaMax, float dtS) {
    const float ep = nonNegative(bounds.positionErrorM);
    const float eTheta = nonNegative(bounds.headingErrorRad);
    const float ev = nonNegative(bounds.speedErrorMps);
    const float latency = nonNegative(bounds.latencyS);
    const float tau = nonNegative(bounds.lagS);
    const float vMax = nonNegative(vMaxMps);
    const float span = vMax + nonNegative(vReverseMps);
    const float dt = nonNegative(dtS);
    // The horizon over which an error acts before a newer measurement corrects it: one tick
    // plus the latency over which the predicted sample's errors act.
    const float horizon = dt + latency;
    RobustMarginTerms t;
    // A dead-band is a speed and a yaw-rate error while it holds: the latter turns the heading
    // by up to d_omega s, the path by v_max d_omega s^2 / 2.
    const float dv = nonNegative(bounds.deadbandMps);
    const float dOmega = nonNegative(bounds.deadbandRadps);
    t.estimate = ep + horizon * (ev + dv + vMax * eTheta) + 0.5f * vMax * dOmega * horizon * horizon;
    // A first-order lag is state the filter does not see: the drive realises the planned
    // acceleration tau late, so it stops up to tau * (speed change) further than planned.
    t.lagAlong = tau * span;
    // Within a horizon the yaw rate reaches its command tau late: the heading trails the model
    // by at most 2 omega_max min(s, tau) at time s, the path by v_max times its integral.
    const float lateMeanS = horizon <= tau ? 0.5f * horizon * horizon : tau * horizon - 0.5f * tau * tau;
    t.lagAcross = 2.0f * nonNegative(omegaMax) * vMax * lateMeanS;
    // A velocity drive takes v + a dt at the start of the tick instead of ramping: up to
    // a_max dt^2 / 2 ahead of the model by the tick's end (the next tick measures it).
    t.speedStep = bounds.drive == DriveResponse::Velocity ? 0.5f * nonNegative(aMax) * dt * dt : 0.0f;
    t.total = t.estimate + t.lagAlong + t.lagAcross + t.speedStep;
    return t;
}

}  // namespace earshot::safety
