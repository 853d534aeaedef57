// SPDX-License-Identifier: MIT
#pragma once
// The paper modes' fallback (FilterParams::relax off): what the filter commands when its QP is
// infeasible, or when the robot is inside its own barrier and the QP's command would bring it
// closer to a physical radius. Only motions whose effect on every distance is known exactly
// under a zero-order hold: braking straight, turning in place, and driving straight along a ray
// that leads away from every obstacle and wall (docs/safety.md, "The paper modes' fallback").
#include "earshot/math/types.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/filter_params.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::safety {

/// h1 below this is inside a barrier; above it, the float rounding of a robot resting on the
/// zero level (about -1e-6) does not count.
inline constexpr float kFallbackInsideH1 = -1e-4f;
/// A command "approaches" a physical radius when, at one of kFallbackSamples evenly spaced
/// instants of the coming tick, the robot is closer to an obstacle's centre (or a wall's segment)
/// than now by more than this [m], or when it is closing in at the start of the tick faster than
/// this per sample interval.
inline constexpr float kFallbackApproachM = 1e-5f;
inline constexpr int kFallbackSamples = 8;
/// Below this speed [m/s] the robot turns in place (its residual speed is braked in the same tick).
inline constexpr float kFallbackRestMps = 1e-3f;
/// The retreat direction must clear every obstacle and wall normal by this cosine (about 3 deg);
/// a robot whose normals leave less room stays where it is.
inline constexpr float kFallbackRetreatMargin = 0.05f;

/// True when any obstacle or wall report of `out` has h1 < kFallbackInsideH1.
[[nodiscard]] bool insideOwnBarrier(const FilterOutputs& out);

/// True when some obstacle's barrier has h2 < 0 while dh1/dt = h2 - c1 h1 < 0: outside the
/// backstepped safe set and closing in (a fast start toward an obstacle). The CBF condition then
/// only makes h2 recover; it does not keep the robot out.
[[nodiscard]] bool closingOutsideSafeSet(const FilterOutputs& out, float c1);

/// True when the command u, held for dtS from `state`, brings the robot closer to the centre of
/// any obstacle or to any wall segment (kFallbackApproachM; the unicycle integrated in closed
/// form at the samples). Distance to a centre and to the physical
/// circle differ by the radius, so this is also the distance to every physical radius.
[[nodiscard]] bool approachesPhysical(const World& world, const UnicycleState& state, const Vec2f& u, float dtS);

/// The fallback command, in this order:
///  1. heading along a ray that leads away from every obstacle and wall (e . n >= 0 for every
///     outward normal n at the robot) and not reversing: drive straight (omega = 0) toward
///     params.recoverySpeedMps;
///  2. moving faster than kFallbackRestMps: brake straight (brakingCommand, omega = 0);
///  3. at rest: brake the residual speed and turn in place toward the direction that clears
///     every normal by the most, if that clears them all by kFallbackRetreatMargin; otherwise
///     hold (omega = 0).
[[nodiscard]] Vec2f physicalFallbackCommand(const World& world, const UnicycleState& state, const FilterParams& params,
                                            float dtS);

}  // namespace earshot::safety
