// SPDX-License-Identifier: MIT
#include "earshot/safety/barrier_rows.hpp"

#include <cmath>

#include "earshot/math/trig.hpp"

namespace earshot::safety {

namespace {

void report(const cbf::BarrierEvaluation& e, BarrierReport& r) {
    r.h1 = e.h1;
    r.h2 = e.h2;
    r.lgH2 = e.lgH2;
    r.rhs = e.rhs;
    r.gradH1 = e.gradH1;
}

}  // namespace

bool impliedByBox(const Vec2f& normal, float offset, const Vec2f& lower, const Vec2f& upper) {
    // The smallest value of normal . u over the box, corner by corner (each term is the
    // smaller of its two ends). A row whose offset lies below it by a margin holds at every
    // input of the box: the QP's optimum lies in the box, so the row can neither cut it off
    // nor narrow the interval of any line through the box (docs/safety.md, "Rows that cannot
    // bind"). The margin, relative to the magnitudes involved, is far above the float
    // rounding of normal . u (a few ulps) and of the QP's feasibility tolerance (1e-5 of the
    // same scale). NaN anywhere fails the comparison: such a row stays in the QP, which
    // rejects it.
    const float ax = normal.x() * lower.x() < normal.x() * upper.x() ? normal.x() * lower.x() : normal.x() * upper.x();
    const float ay = normal.y() * lower.y() < normal.y() * upper.y() ? normal.y() * lower.y() : normal.y() * upper.y();
    const float scale = 1.0f + std::fabs(offset) + std::fabs(ax) + std::fabs(ay);
    return offset + kImpliedMargin * scale <= ax + ay;
}

void assembleBarrierRows(const FilterParams& params, const World& world, const FilterInputs& in, float inflationScale,
                         FilterOutputs& out, RowProblem& problem, RowOrder& order) {
    const math::SinCos heading = math::sinCos(in.state.theta);
    const Vec2f position = in.state.position();
    // A robot coming to rest decays its speed geometrically, and the barrier terms in v^2 and
    // v * (small) reach the subnormal range long before v does, where every float operation
    // costs ~100x on x86 (the loop's p99.9 tail). Below 1e-12 m/s (30 um a year) the speed is
    // zero: flushing there keeps v^2 >= 1e-24, normal. Deterministic on host and MCU alike.
    UnicycleState state = in.state;
    if (std::fabs(state.v) < 1e-12f) {
        state.v = 0.0f;
    }
    const int m = world.obstacles.size();
    const int walls = world.walls.size();
    out.barriers.resize(m);
    out.walls.resize(walls);
    out.inflationScale = inflationScale;
    // Rows in order of criticality (smallest h1 first), so the infeasible fallback drops the
    // least critical barriers. Insertion sort over at most kMaxRows, bounded; it moves only the
    // keys and the row indices, and each row is written to the problem once, at the end.
    float rowH1[kMaxRows];
    qp::HalfPlane built[kMaxRows];
    int n = 0;
    auto insert = [&](int barrier, float h1, const Vec2f& lg, float rhs) {
        built[barrier] = qp::HalfPlane{lg, rhs};
        if (impliedByBox(lg, rhs, problem.lower, problem.upper)) {
            return;  // holds at every input of the box: cannot change the QP's solution
        }
        int k = n++;
        while (k > 0 && rowH1[k - 1] > h1) {
            rowH1[k] = rowH1[k - 1];
            order[static_cast<unsigned>(k)] = order[static_cast<unsigned>(k - 1)];
            --k;
        }
        rowH1[k] = h1;
        order[static_cast<unsigned>(k)] = static_cast<std::uint8_t>(barrier);
    };
    for (int i = 0; i < m; ++i) {
        const Obstacle& o = world.obstacles[i];
        BarrierReport& r = out.barriers[i];
        r.dropped = false;
        const float inflation = o.dBaseM * in.risk * inflationScale + params.holdMarginM;
        const ObstacleBarrier shape =
            obstacleBarrier(o, params.mode, inflation, params.aspect, in.goal, params.goalClearanceM, params.majorCapM);
        r.semiMajorM = shape.semiMajorM;
        r.semiMinorM = shape.semiMinorM;
        r.phiRad = shape.phiRad;
        // Inflating at rate w: both semi-axes grow at w, and the barrier's time derivative
        // joins the constraint (docs/safety.md, "Time-varying barriers").
        const float rate = o.dBaseM * in.riskRate * inflationScale;
        cbf::BarrierGeometry geometry;
        if (rate != 0.0f) {
            Mat2f dQ;
            Mat2f d2Q;
            // sinCos(0) is exactly {0, 1}: a circle's direction needs no trig.
            cbf::ellipseInflationDerivatives(r.semiMajorM, r.semiMinorM, shape.direction, &dQ, &d2Q);
            const float rate2 = rate * rate;
            Mat2f qRate;
            Mat2f qRateRate;
            qRate(0, 0) = dQ(0, 0) * rate;
            qRate(0, 1) = dQ(0, 1) * rate;
            qRate(1, 0) = dQ(1, 0) * rate;
            qRate(1, 1) = dQ(1, 1) * rate;
            qRateRate(0, 0) = d2Q(0, 0) * rate2;
            qRateRate(0, 1) = d2Q(0, 1) * rate2;
            qRateRate(1, 0) = d2Q(1, 0) * rate2;
            qRateRate(1, 1) = d2Q(1, 1) * rate2;
            geometry = cbf::geometryOf(shape.barrier, position, qRate, qRateRate);
        } else {
            geometry = cbf::geometryOf(shape.barrier, position);
        }
        const cbf::BarrierEvaluation e = cbf::evaluate(geometry, state, heading.cos, heading.sin, params.c1, params.c2);
        report(e, r);
        insert(i, e.h1, e.lgH2, e.rhs);
    }
    for (int i = 0; i < walls; ++i) {
        const Wall& w = world.walls[i];
        BarrierReport& r = out.walls[i];
        r.dropped = false;
        r.semiMajorM = w.clearanceM;
        r.semiMinorM = w.clearanceM;
        r.phiRad = math::atan2(w.b.y() - w.a.y(), w.b.x() - w.a.x());
        const cbf::BarrierGeometry geometry = cbf::geometryOf(cbf::SegmentBarrier{w.a, w.b, w.clearanceM}, position);
        const cbf::BarrierEvaluation e = cbf::evaluate(geometry, state, heading.cos, heading.sin, params.c1, params.c2);
        report(e, r);
        // Criticality of a wall: its clearance is a margin, contact is at h1 = -1. Sorting
        // walls by h1 + 1 puts an obstacle's physical violation (h1 < 0) ahead of a wall's
        // clearance violation when the fallback must drop rows.
        insert(m + i, e.h1 + 1.0f, e.lgH2, e.rhs);
    }
    for (int k = 0; k < n; ++k) {
        problem.rows[static_cast<unsigned>(k)] = built[order[static_cast<unsigned>(k)]];
    }
    problem.count = n;
}

}  // namespace earshot::safety
