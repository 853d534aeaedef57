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
    // least critical barriers. Insertion sort over at most kMaxRows, bounded.
    float rowH1[kMaxRows];
    int n = 0;
    auto insert = [&](int barrier, float h1, const Vec2f& lg, float rhs) {
        int k = n++;
        while (k > 0 && rowH1[k - 1] > h1) {
            rowH1[k] = rowH1[k - 1];
            order[static_cast<unsigned>(k)] = order[static_cast<unsigned>(k - 1)];
            problem.rows[static_cast<unsigned>(k)] = problem.rows[static_cast<unsigned>(k - 1)];
            --k;
        }
        rowH1[k] = h1;
        order[static_cast<unsigned>(k)] = static_cast<std::uint8_t>(barrier);
        problem.rows[static_cast<unsigned>(k)] = qp::HalfPlane{lg, rhs};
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
            cbf::ellipseInflationDerivatives(r.semiMajorM, r.semiMinorM, r.phiRad, &dQ, &d2Q);
            geometry = cbf::geometryOf(shape.barrier, position, dQ * rate, d2Q * (rate * rate));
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
    problem.count = n;
}

}  // namespace earshot::safety
