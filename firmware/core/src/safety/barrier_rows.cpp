// SPDX-License-Identifier: MIT
#include "earshot/safety/barrier_rows.hpp"

#include <cmath>
#include <cstring>

#include "earshot/math/trig.hpp"

namespace earshot::safety {

namespace {

void report(const cbf::BarrierEvaluation& e, BarrierReport& r) {
    // Component by component: a Vec2f assignment is an out-of-line Eigen call at -Os.
    r.h1 = e.h1;
    r.h2 = e.h2;
    r.lgH2.x() = e.lgH2.x();
    r.lgH2.y() = e.lgH2.y();
    r.rhs = e.rhs;
    r.gradH1.x() = e.gradH1.x();
    r.gradH1.y() = e.gradH1.y();
}

}  // namespace

namespace {

[[nodiscard]] std::uint32_t bitsOf(float x) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

}  // namespace

const GoalDirection& DirectionMemo::obstacle(int slot, const Vec2f& center, const Vec2f& goal) {
    // Keyed by the bits of the difference goalDirection() works on: equal bits, equal results
    // (signed zeros and NaNs included).
    const std::uint32_t x = bitsOf(goal.x() - center.x());
    const std::uint32_t y = bitsOf(goal.y() - center.y());
    Key& key = obstacleKeys_[slot];
    if (!key.valid || key.x != x || key.y != y) {
        obstacles_[slot] = goalDirection(center, goal);
        key = Key{x, y, true};
        ++computed_;
    }
    return obstacles_[slot];
}

float DirectionMemo::wall(int slot, const Vec2f& a, const Vec2f& b) {
    const float dx = b.x() - a.x();
    const float dy = b.y() - a.y();
    const std::uint32_t x = bitsOf(dx);
    const std::uint32_t y = bitsOf(dy);
    Key& key = wallKeys_[slot];
    if (!key.valid || key.x != x || key.y != y) {
        walls_[slot] = math::atan2(dy, dx);
        key = Key{x, y, true};
        ++computed_;
    }
    return walls_[slot];
}

namespace {

/// The speed the rows use: a robot coming to rest decays its speed geometrically, and the
/// barrier terms in v^2 and v * (small) reach the subnormal range long before v does, where
/// every float operation costs ~100x on x86 (the loop's p99.9 tail). Below 1e-12 m/s (30 um a
/// year) the speed is zero: flushing there keeps v^2 >= 1e-24, normal. Deterministic on host
/// and MCU alike.
[[nodiscard]] UnicycleState flushedState(const UnicycleState& in) {
    UnicycleState state = in;
    if (std::fabs(state.v) < 1e-12f) {
        state.v = 0.0f;
    }
    return state;
}

/// The row of a barrier measured growing, asked at rest: the static part of a growing geometry
/// is the static geometry, bit for bit (geometryOfGrowing adds the time terms to it).
[[nodiscard]] cbf::BarrierEvaluation evaluateStatic(const cbf::BarrierGeometry& growing, const UnicycleState& state,
                                                    const math::SinCos& heading, const FilterParams& params) {
    cbf::BarrierGeometry g = growing;
    g.h1Rate = 0.0f;
    g.gradRate = Vec2f(0.0f, 0.0f);
    g.h1RateRate = 0.0f;
    return cbf::evaluate(g, state, heading.cos, heading.sin, params.c1, params.c2);
}

}  // namespace

void measureBarriers(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                     DirectionMemo& memo, BarrierMeasures& measures) {
    const Vec2f position = in.state.position();
    const int m = world.obstacles.size();
    const int walls = world.walls.size();
    measures.obstacles = m;
    measures.walls = walls;
    for (int i = 0; i < m; ++i) {
        const Obstacle& o = world.obstacles[i];
        BarrierMeasure& b = measures.barriers[i];
        const float inflation = o.dBaseM * in.risk * inflationScale + params.holdMarginM;
        const GoalDirection none;
        const GoalDirection& toGoal =
            params.mode == BarrierMode::Elliptical ? memo.obstacle(i, o.center, in.goal) : none;
        const ObstacleBarrier shape =
            obstacleBarrier(o, params.mode, inflation, params.aspect, toGoal, params.goalClearanceM, params.majorCapM);
        b.semiMajorM = shape.semiMajorM;
        b.semiMinorM = shape.semiMinorM;
        b.phiRad = shape.phiRad;
        // Inflating at rate w: both semi-axes grow at w, and the barrier's time derivative
        // joins the constraint (docs/safety.md, "Time-varying barriers"). sinCos(0) is
        // exactly {0, 1}: a circle's direction needs no trig.
        const float rate = o.dBaseM * in.riskRate * inflationScale;
        b.grows = rate != 0.0f;
        b.geometry = rate != 0.0f ? cbf::geometryOfGrowing(shape.barrier, position, shape.semiMajorM, shape.semiMinorM,
                                                           shape.direction, rate)
                                  : cbf::geometryOf(shape.barrier, position);
    }
    for (int i = 0; i < walls; ++i) {
        const Wall& w = world.walls[i];
        BarrierMeasure& b = measures.barriers[m + i];
        b.semiMajorM = w.clearanceM;
        b.semiMinorM = w.clearanceM;
        b.phiRad = memo.wall(i, w.a, w.b);
        b.grows = false;
        b.geometry = cbf::geometryOf(cbf::SegmentBarrier{w.a, w.b, w.clearanceM}, position);
    }
}

bool measuresInsideSafeSets(const FilterParams& params, const FilterInputs& in, const math::SinCos& heading,
                            const BarrierMeasures& measures) {
    // h2 exactly as cbf::evaluate forms it (the same operations in the same order).
    const float v = flushedState(in.state).v;
    for (int i = 0; i < measures.obstacles; ++i) {
        const cbf::BarrierGeometry& g = measures.barriers[i].geometry;
        const float gradAlong = g.grad.x() * heading.cos + g.grad.y() * heading.sin;
        const float lfH1 = v * gradAlong + g.h1Rate;
        const float h2 = params.c1 * g.h1 + lfH1;
        if (g.h1 < 0.0f || h2 < 0.0f) {
            return false;
        }
    }
    return true;
}

void buildBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in,
                      const math::SinCos& heading, float inflationScale, const BarrierMeasures& measures,
                      FilterOutputs& out, RowProblem& problem, RowOrder& order) {
    const UnicycleState state = flushedState(in.state);

    const int m = measures.obstacles;
    const int walls = measures.walls;
    out.barriers.resize(m);
    out.walls.resize(walls);
    out.inflationScale = inflationScale;
    // Rows in order of criticality (smallest h1 first), so the infeasible fallback drops the
    // least critical barriers. Insertion sort over at most kMaxProblemRows, bounded; it moves only the
    // keys and the row indices, and each row is written to the problem once, at the end.
    float rowH1[kMaxProblemRows];
    float builtX[kMaxProblemRows];  // rows by barrier, as plain floats (no zero-initialised HalfPlanes)
    float builtY[kMaxProblemRows];
    float builtOffset[kMaxProblemRows];
    std::uint8_t builtOrigin[kMaxProblemRows];  // the order[] entry of built row b
    const float lowerX = problem.lower.x();
    const float lowerY = problem.lower.y();
    const float upperX = problem.upper.x();
    const float upperY = problem.upper.y();
    int n = 0;
    // A row joins the problem in order of its key (insertion sort, bounded by kMaxProblemRows).
    auto insert = [&](int built, float key) {
        int k = n++;
        while (k > 0 && rowH1[k - 1] > key) {
            rowH1[k] = rowH1[k - 1];
            order[static_cast<unsigned>(k)] = order[static_cast<unsigned>(k - 1)];
            --k;
        }
        rowH1[k] = key;
        order[static_cast<unsigned>(k)] = static_cast<std::uint8_t>(built);
    };
    for (int i = 0; i < m + walls; ++i) {
        const BarrierMeasure& b = measures.barriers[i];
        BarrierReport& r = i < m ? out.barriers[i] : out.walls[i - m];
        r.dropped = false;
        r.semiMajorM = b.semiMajorM;
        r.semiMinorM = b.semiMinorM;
        r.phiRad = b.phiRad;
        // Measured growing but asked static (the held step after a rejected probe): the
        // static part of a growing geometry is the static geometry, bit for bit.
        const bool staticOnly = b.grows && !(world.obstacles[i].dBaseM * in.riskRate * inflationScale != 0.0f);
        const cbf::BarrierEvaluation e =
            staticOnly ? evaluateStatic(b.geometry, state, heading, params)
                       : cbf::evaluate(b.geometry, state, heading.cos, heading.sin, params.c1, params.c2);
        report(e, r);
        builtX[i] = e.lgH2.x();
        builtY[i] = e.lgH2.y();
        builtOffset[i] = e.rhs;
        builtOrigin[i] = static_cast<std::uint8_t>(i);
        if (impliedByBoxScalar(e.lgH2.x(), e.lgH2.y(), e.rhs, lowerX, lowerY, upperX, upperY)) {
            continue;  // holds at every input of the box: cannot change the QP's solution
        }
        // Criticality of a wall: its clearance is a margin, contact is at h1 = -1. Sorting
        // walls by h1 + 1 puts an obstacle's physical violation (h1 < 0) ahead of a wall's
        // clearance violation when the fallback must drop rows.
        insert(i, i < m ? e.h1 : e.h1 + 1.0f);
    }
    if (params.relax && params.mode != BarrierMode::Nominal) {
        // Guards: inside a barrier (h1 < 0) only its recovery holds the robot, and an
        // ellipse's gradient is not radial: its physical circle keeps the obstacle out.
        const Vec2f position = state.position();
        int guards = 0;
        for (int i = 0; i < m && guards < kMaxGuardRows; ++i) {
            const BarrierReport& r = out.barriers[i];
            if (!(r.h1 < 0.0f) || !(r.semiMajorM > r.semiMinorM)) continue;  // a circle's recovery is radial
            const Obstacle& o = world.obstacles[i];
            const float radius = o.radiusM + params.holdMarginM;
            const cbf::BarrierGeometry g = cbf::geometryOf(cbf::makeCircle(o.center, radius), position);
            if (!(g.h1 >= 0.0f)) continue;  // inside the circle too: the barrier's recovery alone
            const cbf::BarrierEvaluation e = cbf::evaluate(g, state, heading.cos, heading.sin, params.c1, params.c2);
            const int b = m + walls + guards++;
            builtX[b] = e.lgH2.x();
            builtY[b] = e.lgH2.y();
            builtOffset[b] = e.rhs;
            builtOrigin[b] = static_cast<std::uint8_t>(kGuardRow + i);
            if (!impliedByBoxScalar(e.lgH2.x(), e.lgH2.y(), e.rhs, lowerX, lowerY, upperX, upperY)) {
                insert(b, e.h1);
            }
        }
    }
    for (int k = 0; k < n; ++k) {
        const unsigned b = order[static_cast<unsigned>(k)];
        qp::HalfPlane& row = problem.rows[static_cast<unsigned>(k)];
        row.normal.x() = builtX[b];
        row.normal.y() = builtY[b];
        row.offset = builtOffset[b];
        order[static_cast<unsigned>(k)] = builtOrigin[b];
    }
    problem.count = n;
}

void assembleBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                         FilterOutputs& out, RowProblem& problem, RowOrder& order, DirectionMemo& memo,
                         BarrierMeasures& measures) {
    measureBarriers(params, world, in, inflationScale, memo, measures);
    buildBarrierRows(params, world, in, math::sinCos(in.state.theta), inflationScale, measures, out, problem, order);
}

}  // namespace earshot::safety
