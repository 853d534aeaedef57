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
    // plus the uncompensated latency.
    const float horizon = dt + latency;
    RobustMarginTerms t;
    t.estimate = ep + horizon * (ev + vMax * eTheta);
    t.lagAcross = 2.0f * tau * nonNegative(omegaMax) * vMax * horizon;
    if (bounds.drive == DriveResponse::Velocity) {
        // The lag trails the commanded speed steps by tau, the steps lead the model's ramp by
        // dt / 2: each shifts the path by at most its time times the speed change.
        t.lagAlong = (tau > 0.5f * dt ? tau : 0.5f * dt) * span;
        t.speedStep = 0.125f * nonNegative(aMax) * dt * dt;  // within a tick
    } else {
        t.lagAlong = tau * span;
    }
    t.total = t.estimate + t.lagAlong + t.lagAcross + t.speedStep;
    return t;
}

}  // namespace earshot::safety
