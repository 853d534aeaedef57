// SPDX-License-Identifier: MIT
#pragma once
// The nominal command toward a target: the paper's law, or a speed-scheduled law that reaches
// any target from any start state (docs/navigation.md).
#include <cstdint>

#include "earshot/math/types.hpp"

namespace earshot::control {

enum class NominalLaw : std::uint8_t {
    Paper,      ///< a = -k1 (v - v_des), omega = -k2 wrap(theta - theta_des)
    Scheduled,  ///< the paper's steering with a speed that fits the turn and stops at the goal
};

struct NominalGains {
    float k1 = 1.0f;        ///< speed gain [1/s]
    float k2 = 1.0f;        ///< heading gain [1/s]
    float vDesMps = 0.5f;   ///< desired forward speed [m/s]
    float aMax = 2.5f;      ///< |a| bound [m/s^2]
    float omegaMax = 1.0f;  ///< |omega| bound [rad/s]
    NominalLaw law = NominalLaw::Paper;
};

/// What the scheduled law needs besides the gains.
struct TargetKind {
    bool stop = false;  ///< the final goal: arrive slowly enough to stop there
    float dtS = 0.1f;   ///< control period: braking to a lower speed takes effect within it
};

/// a_nom = -k1 (v - v_des), omega_nom = -k2 wrap(theta - theta_des), theta_des = heading to the
/// target, both saturated to the box. A non-finite state or target gives (0, 0).
[[nodiscard]] Vec2f nominalCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains);

/// The scheduled law. Steering: omega = k2 e + 2 v sin(e) / d (e the bearing error, d the
/// distance: the paper's term plus pure pursuit's feed-forward), saturated. Speed target: v_des,
/// lowered to omega_max d / (2 sin|e|) so that the target never falls inside the turning circle,
/// zero while the target is more than 90 deg off the heading (turn in place), and, for a stop,
/// at most sqrt(a_max d) so the robot arrives slowly. Speeding up follows k1 (never past the
/// target speed within a tick); slowing down brakes at up to a_max. A non-finite state or
/// target gives (0, 0).
[[nodiscard]] Vec2f scheduledCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains,
                                     const TargetKind& kind);

/// The law `gains.law` selects.
[[nodiscard]] inline Vec2f nominalFor(const UnicycleState& state, const Vec2f& target, const NominalGains& gains,
                                      const TargetKind& kind) {
    return gains.law == NominalLaw::Scheduled ? scheduledCommand(state, target, gains, kind)
                                              : nominalCommand(state, target, gains);
}

}  // namespace earshot::control
