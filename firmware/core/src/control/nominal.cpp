// SPDX-License-Identifier: MIT
#include "earshot/control/nominal.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::control {

Vec2f nominalCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains) {
    if (!math::isFinite(state) || !math::isFinite(target)) {
        return Vec2f::Zero();
    }
    const float thetaDes = math::atan2(target.y() - state.y, target.x() - state.x);
    const float a = -gains.k1 * (state.v - gains.vDesMps);
    const float omega = -gains.k2 * math::wrapAngle(state.theta - thetaDes);
    return Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax),
                 math::clampFinite(omega, -gains.omegaMax, gains.omegaMax));
}

Vec2f scheduledCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains,
                       const TargetKind& kind) {
    if (!math::isFinite(state) || !math::isFinite(target)) {
        return Vec2f::Zero();
    }
    const float dx = target.x() - state.x;
    const float dy = target.y() - state.y;
    const float d = std::sqrt(dx * dx + dy * dy);
    const float error = math::wrapAngle(math::atan2(dy, dx) - state.theta);  // bearing error e
    const float absError = std::fabs(error);
    const float sinError = math::sin(error);
    // The bearing of a fixed target turns at v sin(e) / d as the robot moves; steering adds
    // twice that (pure pursuit's arc through the target) to the paper's k2 e, so that e decays
    // at k2 whatever the speed, until omega saturates.
    const float v = state.v > 0.0f ? state.v : 0.0f;
    const float feedForward = d > 1e-3f ? 2.0f * v * sinError / d : 0.0f;
    const float omega = math::clampFinite(gains.k2 * error + feedForward, -gains.omegaMax, gains.omegaMax);

    float vRef = 0.0f;
    if (absError < math::kHalfPi) {
        // Saturated steering still shrinks |e| (at omega_max / 2 or faster) while
        // v sin|e| / d <= omega_max / 2: a target inside the turning circle is approached
        // slowly, never circled.
        vRef = gains.vDesMps;
        const float turn = gains.omegaMax * d;
        const float absSin = std::fabs(sinError);
        if (turn < 2.0f * vRef * absSin) {
            vRef = turn / (2.0f * absSin);
        }
        if (kind.stop) {
            const float vStop = std::sqrt(gains.aMax * d);  // braking at a_max / 2 stops at d
            vRef = vStop < vRef ? vStop : vRef;
        }
    }
    float a = 0.0f;
    if (state.v > vRef) {
        a = (vRef - state.v) / kind.dtS;  // reach the lower speed within the tick, within a_max
    } else {
        a = gains.k1 * (vRef - state.v);
        const float deadbeat = (vRef - state.v) / kind.dtS;
        a = deadbeat < a ? deadbeat : a;
    }
    return Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax), omega);
}

}  // namespace earshot::control
