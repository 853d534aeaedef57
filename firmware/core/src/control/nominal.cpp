// SPDX-License-Identifier: MIT
#include "earshot/control/nominal.hpp"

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

}  // namespace earshot::control
