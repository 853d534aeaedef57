// SPDX-License-Identifier: MIT
#include "earshot/safety/robust_margin.hpp"

#include "earshot/math/scalar.hpp"

namespace earshot::safety {
namespace {

float nonNegative(float x) { return math::isFinite(x) && x > 0.0f ? x : 0.0f; }

/// kappa / dt - tau / dt - 1/2 for x = dt / tau, in [0, 1/2]: its series x/12 - x^3/720 +
/// x^5/30240 - x^7/1209600 below x = 1, where the difference would cancel (error < 3e-8); raised
/// by 1e-4 of itself to stay a bound under float rounding (the direct form loses up to 2e-5).
float stepAhead(float dt, float tau) {
    if (!(tau > 0.0f) || !(dt > 0.0f)) return 0.5f;
    const float x = dt / tau;
    const float x2 = x * x;
    const float f = x < 1.0f ? x * (1.0f / 12.0f - x2 * (1.0f / 720.0f - x2 * (1.0f / 30240.0f - x2 / 1209600.0f)))
                             : 1.0f / (1.0f - math::expNeg(x)) - 1.0f / x - 0.5f;
    const float raised = f * 1.0001f;
    return raised < 0.0f ? 0.0f : (raised > 0.5f ? 0.5f : raised);
}

}  // namespace

float setpointWindow(const UncertaintyBounds& bounds) { return nonNegative(bounds.speedErrorMps); }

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
    // A first-order lag is state the filter does not see. Driven with the acceleration, it
    // realises the plan tau late and stops up to tau * (speed change) further than planned. A
    // velocity drive given the led set-point follows the plan except for its speed error e
    // against the set-point, which decays with tau and adds tau * e to the path; e is the
    // estimate's error plus the set-point's window about the estimate. And a lag that is never
    // told to reverse cannot brake faster than v / tau: below a_max tau it stops up to
    // a_max tau^2 / 2 further than planned (so do braking ticks, which step the command to 0).
    t.lagAlong = bounds.drive == DriveResponse::Velocity
                     ? tau * (ev + setpointWindow(bounds)) + 0.5f * nonNegative(aMax) * tau * tau
                     : tau * span;
    // Within a horizon the yaw rate reaches its command tau late: the heading trails the model
    // by at most 2 omega_max min(s, tau) at time s, the path by v_max times its integral.
    const float lateMeanS = horizon <= tau ? 0.5f * horizon * horizon : tau * horizon - 0.5f * tau * tau;
    t.lagAcross = 2.0f * nonNegative(omegaMax) * vMax * lateMeanS;
    // A velocity drive given the led command y(s) = u + (v0 - u) e^(-s/tau) meets the model's
    // ramp at the tick's ends and runs ahead of it in between (it accelerates first): by
    // a dt (kappa - tau - dt / 2) at the tick's end, kappa = dt / (1 - e^(-dt/tau)), which is
    // a dt^2 / 2 without a lag (the step) and about a dt^3 / (12 tau) for a long one. The next
    // tick measures it.
    t.speedStep = bounds.drive == DriveResponse::Velocity ? nonNegative(aMax) * dt * dt * stepAhead(dt, tau) : 0.0f;
    t.total = t.estimate + t.lagAlong + t.lagAcross + t.speedStep;
    return t;
}

}  // namespace earshot::safety
