// SPDX-License-Identifier: MIT
#pragma once
// The paper's nominal waypoint-following command.
#include "earshot/math/types.hpp"

namespace earshot::control {

struct NominalGains {
    float k1 = 1.0f;        ///< speed gain [1/s]
    float k2 = 1.0f;        ///< heading gain [1/s]
    float vDesMps = 0.5f;   ///< desired forward speed [m/s]
    float aMax = 2.5f;      ///< |a| bound [m/s^2]
    float omegaMax = 1.0f;  ///< |omega| bound [rad/s]
};

/// a_nom = -k1 (v - v_des), omega_nom = -k2 wrap(theta - theta_des), theta_des = heading to the
/// target, both saturated to the box. A non-finite state or target gives (0, 0).
[[nodiscard]] Vec2f nominalCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains);

}  // namespace earshot::control
