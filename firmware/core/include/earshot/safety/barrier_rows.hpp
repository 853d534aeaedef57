// SPDX-License-Identifier: MIT
#pragma once
// Barrier assembly: one CBF constraint row per obstacle and wall, with the per-barrier reports.
// Obstacles become circles or goal-aligned ellipses inflated by the risk; walls become capsules.
#include <array>
#include <cmath>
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

/// Guard rows (with relax): an obstacle whose ellipse holds the robot also gets the circle of
/// its physical radius (plus the hold margin) as a row, while the robot is outside it, so that
/// no way out of a barrier leads into the obstacle (docs/safety.md). At most this many a tick
/// (the most critical first, as the rows are ordered), within the QP's 32 rows.
inline constexpr int kMaxGuardRows =
    qp::kMaxSupportedRows - kMaxRows < kMaxObstacles ? qp::kMaxSupportedRows - kMaxRows : kMaxObstacles;
inline constexpr int kMaxProblemRows = kMaxRows + kMaxGuardRows;
using RowProblem = qp::BasicProblem<kMaxProblemRows>;

/// Which barrier each QP row came from: obstacle i is i, wall j is obstacles.size() + j, and
/// obstacle i's guard row kGuardRow + i.
using RowOrder = std::array<std::uint8_t, kMaxProblemRows>;
inline constexpr int kGuardRow = 128;
static_assert(kMaxObstacles <= kGuardRow && kMaxRows <= kGuardRow, "row origins fit a byte");

/// The shape the filter gives one obstacle at a given inflation [m].
struct ObstacleBarrier {
    cbf::QuadraticBarrier barrier;
    float semiMajorM = 0.0f;  ///< along phiRad (equals semiMinorM for circles)
    float semiMinorM = 0.0f;
    float phiRad = 0.0f;
    /// math::sinCos(phiRad), kept for the inflation derivatives ({0, 1} for circles: phi = 0).
    math::SinCos direction{0.0f, 1.0f};
};

/// What a goal-aligned ellipse takes from the way from its obstacle's centre to the goal: the
/// distance, the direction phi = atan2 and math::sinCos(phi). Functions of that difference alone.
struct GoalDirection {
    float distanceM = 0.0f;
    float phiRad = 0.0f;
    math::SinCos axis{0.0f, 1.0f};
};

/// The goal direction of `center` computed in full (a square root, an atan2 and a sinCos).
[[nodiscard]] inline GoalDirection goalDirection(const Vec2f& center, const Vec2f& goal) {
    GoalDirection d;
    const float dx = goal.x() - center.x();
    const float dy = goal.y() - center.y();
    d.distanceM = Vec2f(dx, dy).norm();
    d.phiRad = math::atan2(dy, dx);
    d.axis = math::sinCos(d.phiRad);
    return d;
}

/// Remembers each obstacle slot's and wall slot's last direction, keyed by the bits of the
/// difference it was computed from, so a direction is computed once while the goal and the
/// obstacle stay where they are (every evaluation of a tick, and tick after tick on one leg):
/// bit for bit what goalDirection() and atan2 return. 24 entries, no allocation.
class DirectionMemo {
public:
    /// goalDirection(center, goal) of obstacle slot `slot` (0 <= slot < kMaxObstacles).
    [[nodiscard]] const GoalDirection& obstacle(int slot, const Vec2f& center, const Vec2f& goal);
    /// atan2(b - a) of wall slot `slot` (0 <= slot < kMaxWalls), the wall's reported direction.
    [[nodiscard]] float wall(int slot, const Vec2f& a, const Vec2f& b);
    /// Directions computed so far, not found in the memo (a wrapping count).
    [[nodiscard]] std::uint32_t computed() const { return computed_; }

private:
    struct Key {
        std::uint32_t x = 0;
        std::uint32_t y = 0;
        bool valid = false;
    };
    Key obstacleKeys_[kMaxObstacles];
    GoalDirection obstacles_[kMaxObstacles];
    Key wallKeys_[kMaxWalls];
    float walls_[kMaxWalls] = {};
    std::uint32_t computed_ = 0;
};

/// Circle of radius r + inflation, or (Elliptical) the ellipse with semi-axes aspect r +
/// inflation along the direction to the goal and r + inflation across; goalClearanceM > 0 shortens
/// the major semi-axis so the ellipse ends that far before the goal (never below the minor one).
/// `toGoal` is goalDirection(obstacle.center, goal) (unused for circles).
/// Inline: the filter builds one per obstacle per evaluation, in place.
/// majorBeyondMinorM > 0 caps the major semi-axis at the minor one plus that much.
[[nodiscard]] inline ObstacleBarrier obstacleBarrier(const Obstacle& obstacle, BarrierMode mode, float inflationM,
                                                     float aspect, const GoalDirection& toGoal, float goalClearanceM,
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
        const float reach = toGoal.distanceM - goalClearanceM;
        major = reach < major ? (reach > minor ? reach : minor) : major;
    }
    if (majorBeyondMinorM > 0.0f && major > minor + majorBeyondMinorM) {
        major = minor + majorBeyondMinorM;
    }
    return ObstacleBarrier{cbf::makeEllipse(obstacle.center, major, minor, toGoal.axis), major, minor, toGoal.phiRad,
                           toGoal.axis};
}

/// The same, computing the goal direction in full.
[[nodiscard]] inline ObstacleBarrier obstacleBarrier(const Obstacle& obstacle, BarrierMode mode, float inflationM,
                                                     float aspect, const Vec2f& goal, float goalClearanceM,
                                                     float majorBeyondMinorM = 0.0f) {
    const GoalDirection toGoal =
        mode == BarrierMode::Elliptical ? goalDirection(obstacle.center, goal) : GoalDirection{};
    return obstacleBarrier(obstacle, mode, inflationM, aspect, toGoal, goalClearanceM, majorBeyondMinorM);
}

/// Relative margin by which a row must hold over the whole input box to be left out of the QP.
inline constexpr float kImpliedMargin = 1e-3f;

/// impliedByBox on plain floats (inline: it runs once per row per assembly).
[[nodiscard]] inline bool impliedByBoxScalar(float nx, float ny, float offset, float lowerX, float lowerY, float upperX,
                                             float upperY) {
    // The smallest value of normal . u over the box, axis by axis (each term is the smaller of
    // its two ends). A row whose offset lies below it by a margin holds at every input of the
    // box; the QP's optimum lies in the box, so the row can neither cut it off nor narrow the
    // interval of any line through the box (docs/safety.md, "Rows that cannot bind"). The
    // margin, relative to the magnitudes involved, is far above the float rounding of
    // normal . u (a few ulps) and the QP's feasibility tolerance (1e-5 of the same scale).
    // NaN anywhere fails the comparison: such a row stays in the QP, which rejects it.
    const float xl = nx * lowerX;
    const float xu = nx * upperX;
    const float yl = ny * lowerY;
    const float yu = ny * upperY;
    const float ax = xl < xu ? xl : xu;
    const float ay = yl < yu ? yl : yu;
    const float scale = 1.0f + std::fabs(offset) + std::fabs(ax) + std::fabs(ay);
    return offset + kImpliedMargin * scale <= ax + ay;
}

/// True when the row normal . u >= offset holds, by kImpliedMargin (relative), at every u of the
/// box [lower, upper]: such a row cannot bind, and leaving it out of the QP leaves its solution
/// unchanged (docs/safety.md). False for any NaN.
[[nodiscard]] inline bool impliedByBox(const Vec2f& normal, float offset, const Vec2f& lower, const Vec2f& upper) {
    return impliedByBoxScalar(normal.x(), normal.y(), offset, lower.x(), lower.y(), upper.x(), upper.y());
}

/// One barrier's shape and local geometry at the robot (time terms included when it grows):
/// everything its row is built from.
struct BarrierMeasure {
    cbf::BarrierGeometry geometry;
    float semiMajorM = 0.0f;
    float semiMinorM = 0.0f;
    float phiRad = 0.0f;
    bool grows = false;  ///< measured with time terms (a growing obstacle)
};

/// The measures of every barrier of a World: obstacles in World order, then walls.
struct BarrierMeasures {
    BarrierMeasure barriers[kMaxRows];
    int obstacles = 0;
    int walls = 0;
};

/// Measures every barrier of `world` at `inflationScale` of the inflation `in.risk` asks for,
/// growing at in.riskRate (the expensive part of an assembly: shapes, directions, geometry).
void measureBarriers(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                     DirectionMemo& memo, BarrierMeasures& measures);

/// True when the robot is inside every obstacle barrier's safe set: h1 >= 0 and h2 >= 0, h2
/// exactly as the rows give it (the inflation governor's first test, before any row is built).
/// `heading` is math::sinCos(in.state.theta).
[[nodiscard]] bool measuresInsideSafeSets(const FilterParams& params, const FilterInputs& in,
                                          const math::SinCos& heading, const BarrierMeasures& measures);

/// The rows and reports from `measures` (taken at `inflationScale` for `world` and `in`, or at
/// the same sizes growing at another rate, when in.riskRate is 0: the static part is used), most
/// critical (smallest h1) first; `order` maps rows back to barriers. Rows that hold at every
/// input of problem's box (impliedByBox) are reported but left out of the rows. Bounded:
/// O(kMaxRows^2) for the ordering. `heading` is math::sinCos(in.state.theta).
void buildBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in,
                      const math::SinCos& heading, float inflationScale, const BarrierMeasures& measures,
                      FilterOutputs& out, RowProblem& problem, RowOrder& order);

/// measureBarriers then buildBarrierRows: every barrier of `world` into out's reports and
/// problem's rows. `memo` holds the goal directions (DirectionMemo; the result is the same with
/// any memo), `measures` is scratch space (left holding this assembly's measures).
void assembleBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                         FilterOutputs& out, RowProblem& problem, RowOrder& order, DirectionMemo& memo,
                         BarrierMeasures& measures);

}  // namespace earshot::safety
