// SPDX-License-Identifier: MIT
#pragma once
// Barrier assembly: one CBF constraint row per obstacle and wall, with the per-barrier reports.
// Obstacles become circles or goal-aligned ellipses inflated by the risk; walls become capsules.
#include <array>
#include <cstdint>

#include "earshot/cbf/backstepping.hpp"
#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/cbf/segment_barrier.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/qp/qp2.hpp"
#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/filter_params.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::safety {

using RowProblem = qp::BasicProblem<kMaxRows>;

/// Which barrier each QP row came from: obstacle i is i, wall j is obstacles.size() + j.
using RowOrder = std::array<std::uint8_t, kMaxRows>;

/// The shape the filter gives one obstacle at a given inflation [m].
struct ObstacleBarrier {
    cbf::QuadraticBarrier barrier;
    float semiMajorM = 0.0f;  ///< along phiRad (equals semiMinorM for circles)
    float semiMinorM = 0.0f;
    float phiRad = 0.0f;
    /// math::sinCos(phiRad), kept for the inflation derivatives ({0, 1} for circles: phi = 0).
    math::SinCos direction{0.0f, 1.0f};
};

/// Circle of radius r + inflation, or (Elliptical) the ellipse with semi-axes aspect r +
/// inflation along the direction to `goal` and r + inflation across; goalClearanceM > 0 shortens
/// the major semi-axis so the ellipse ends that far before the goal (never below the minor one).
/// Inline: the filter builds one per obstacle per evaluation, in place.
/// majorBeyondMinorM > 0 caps the major semi-axis at the minor one plus that much.
[[nodiscard]] inline ObstacleBarrier obstacleBarrier(const Obstacle& obstacle, BarrierMode mode, float inflationM,
                                                     float aspect, const Vec2f& goal, float goalClearanceM,
                                                     float majorBeyondMinorM = 0.0f) {
    // Each shape is built straight into the result (no copy of the quadratic form: a copy through
    // memory costs a store-forwarding stall per barrier on x86).
    const float minor = obstacle.radiusM + inflationM;
    if (mode != BarrierMode::Elliptical) {
        return ObstacleBarrier{cbf::makeCircle(obstacle.center, minor), minor, minor, 0.0f, math::SinCos{0.0f, 1.0f}};
    }
    // Goal-aligned: the major axis points from the obstacle to the robot's current target.
    float major = aspect * obstacle.radiusM + inflationM;
    if (goalClearanceM > 0.0f) {
        // Never let the elongation cover the waypoint: end goalClearance short of it.
        const float reach = (goal - obstacle.center).norm() - goalClearanceM;
        major = reach < major ? (reach > minor ? reach : minor) : major;
    }
    if (majorBeyondMinorM > 0.0f && major > minor + majorBeyondMinorM) {
        major = minor + majorBeyondMinorM;
    }
    const float phi = math::atan2(goal.y() - obstacle.center.y(), goal.x() - obstacle.center.x());
    const math::SinCos direction = math::sinCos(phi);
    return ObstacleBarrier{cbf::makeEllipse(obstacle.center, major, minor, direction), major, minor, phi, direction};
}

/// Relative margin by which a row must hold over the whole input box to be left out of the QP.
inline constexpr float kImpliedMargin = 1e-3f;

/// True when the row normal . u >= offset holds, by kImpliedMargin (relative), at every u of the
/// box [lower, upper]: such a row cannot bind, and leaving it out of the QP leaves its solution
/// unchanged (docs/safety.md). False for any NaN.
[[nodiscard]] bool impliedByBox(const Vec2f& normal, float offset, const Vec2f& lower, const Vec2f& upper);

/// Evaluates every barrier of `world` at `inflationScale` of the inflation `in.risk` asks for
/// (growing at in.riskRate) into out's reports and problem's rows, most critical (smallest h1)
/// first; `order` maps rows back to barriers. Rows that hold at every input of problem's box
/// (impliedByBox) are reported but left out of the rows. Bounded: O(kMaxRows^2) for the
/// ordering.
void assembleBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                         FilterOutputs& out, RowProblem& problem, RowOrder& order);

}  // namespace earshot::safety
