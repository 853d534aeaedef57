// SPDX-License-Identifier: MIT
#include "earshot/safety/safety_filter.hpp"

#include <cmath>
#include <cstdint>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::safety {
namespace {

void bump(std::uint32_t& counter, std::uint32_t by = 1u) {
    counter = (counter > UINT32_MAX - by) ? UINT32_MAX : counter + by;
}

[[nodiscard]] bool validInputs(const FilterInputs& in, float risk, float riskRate) {
    if (in.obstacleCount < 0 || in.obstacleCount > kMaxObstacles || in.wallCount < 0 || in.wallCount > kMaxWalls) {
        return false;
    }
    if (!math::isFinite(in.state) || !math::isFinite(in.goal) || !math::isFinite(in.steerTarget) ||
        !math::isFinite(risk) || risk < 0.0f || risk > 1.0f || !math::isFinite(riskRate)) {
        return false;
    }
    for (int i = 0; i < in.obstacleCount; ++i) {
        const Obstacle& o = in.obstacles[static_cast<unsigned>(i)];
        if (!math::isFinite(o.center) || !math::isFinite(o.radiusM) || !math::isFinite(o.dBaseM) ||
            !(o.radiusM > 0.0f) || o.dBaseM < 0.0f) {
            return false;
        }
    }
    for (int i = 0; i < in.wallCount; ++i) {
        const Wall& w = in.walls[static_cast<unsigned>(i)];
        if (!math::isFinite(w.a) || !math::isFinite(w.b) || !math::isFinite(w.clearanceM) || !(w.clearanceM > 0.0f)) {
            return false;
        }
    }
    return in.mode == BarrierMode::Nominal || in.mode == BarrierMode::Circular ||
           in.mode == BarrierMode::Elliptical;
}

[[nodiscard]] Vec2f brakingCommand(const UnicycleState& state, float dtS, float aMax) {
    const float v = state.v;
    const float brake = math::isFinite(v) && dtS > 0.0f ? -v / dtS : 0.0f;
    return Vec2f(math::clampFinite(brake, -aMax, aMax), 0.0f);
}

// Bisection steps for the largest feasible inflation scale: 1/64 of the margin.
constexpr int kInflationBisections = 6;

}  // namespace

SafetyFilter::SafetyFilter(const FilterParams& params) : params_(params) {}

cbf::QuadraticBarrier SafetyFilter::barrierFor(const Obstacle& obstacle, BarrierMode mode, float inflationM,
                                               float aspect, const Vec2f& goal, float* semiMajorM,
                                               float* semiMinorM, float* phiRad, float goalClearanceM) {
    const float minor = obstacle.radiusM + inflationM;
    if (mode != BarrierMode::Elliptical) {
        *semiMajorM = minor;
        *semiMinorM = minor;
        *phiRad = 0.0f;
        return cbf::makeCircle(obstacle.center, minor);
    }
    // Goal-aligned: the major axis points from the obstacle to the robot's current target.
    float major = aspect * obstacle.radiusM + inflationM;
    if (goalClearanceM > 0.0f) {
        // Never let the elongation cover the waypoint: end goalClearance short of it.
        const float reach = (goal - obstacle.center).norm() - goalClearanceM;
        major = reach < major ? (reach > minor ? reach : minor) : major;
    }
    const float phi = math::atan2(goal.y() - obstacle.center.y(), goal.x() - obstacle.center.x());
    *semiMajorM = major;
    *semiMinorM = minor;
    *phiRad = phi;
    return cbf::makeEllipse(obstacle.center, major, minor, phi);
}

void SafetyFilter::assemble(const FilterInputs& in, float risk, float riskRate, float inflationScale,
                            FilterOutputs& out, RowProblem& problem, std::uint8_t* order) const {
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
    const int m = in.obstacleCount;
    const int walls = in.wallCount;
    out.barrierCount = m;
    out.wallCount = walls;
    out.inflationScale = inflationScale;
    // Rows in order of criticality (smallest h1 first), so the infeasible fallback drops the
    // least critical barriers. Insertion sort over at most kMaxRows, bounded.
    float rowH1[kMaxRows];
    int n = 0;
    auto insert = [&](int barrier, float h1, const Vec2f& lg, float rhs) {
        int k = n++;
        while (k > 0 && rowH1[k - 1] > h1) {
            rowH1[k] = rowH1[k - 1];
            order[k] = order[k - 1];
            problem.rows[static_cast<unsigned>(k)] = problem.rows[static_cast<unsigned>(k - 1)];
            --k;
        }
        rowH1[k] = h1;
        order[k] = static_cast<std::uint8_t>(barrier);
        problem.rows[static_cast<unsigned>(k)] = qp::HalfPlane{lg, rhs};
    };
    for (int i = 0; i < m; ++i) {
        const Obstacle& o = in.obstacles[static_cast<unsigned>(i)];
        BarrierReport& report = out.barriers[static_cast<unsigned>(i)];
        report.dropped = false;
        const float inflation = o.dBaseM * risk * inflationScale + params_.holdMarginM;
        const cbf::QuadraticBarrier barrier = barrierFor(o, in.mode, inflation, params_.aspect, in.goal,
                                                         &report.semiMajorM, &report.semiMinorM, &report.phiRad,
                                                         params_.goalClearanceM);
        // Inflating at rate w: both semi-axes grow at w, and the barrier's time derivative
        // joins the constraint (docs/math.md, "time-varying barriers").
        const float rate = o.dBaseM * riskRate * inflationScale;
        cbf::BarrierGeometry geometry;
        if (rate != 0.0f) {
            Mat2f dQ;
            Mat2f d2Q;
            cbf::ellipseInflationDerivatives(report.semiMajorM, report.semiMinorM, report.phiRad, &dQ, &d2Q);
            geometry = cbf::geometryOf(barrier, position, dQ * rate, d2Q * (rate * rate));
        } else {
            geometry = cbf::geometryOf(barrier, position);
        }
        const cbf::BarrierEvaluation e =
            cbf::evaluate(geometry, state, heading.cos, heading.sin, params_.c1, params_.c2);
        report.h1 = e.h1;
        report.h2 = e.h2;
        report.lgH2 = e.lgH2;
        report.rhs = e.rhs;
        report.gradH1 = e.gradH1;
        insert(i, e.h1, e.lgH2, e.rhs);
    }
    for (int i = 0; i < walls; ++i) {
        const Wall& w = in.walls[static_cast<unsigned>(i)];
        BarrierReport& report = out.walls[static_cast<unsigned>(i)];
        report.dropped = false;
        report.semiMajorM = w.clearanceM;
        report.semiMinorM = w.clearanceM;
        report.phiRad = math::atan2(w.b.y() - w.a.y(), w.b.x() - w.a.x());
        const cbf::BarrierGeometry geometry = cbf::geometryOf(cbf::SegmentBarrier{w.a, w.b, w.clearanceM}, position);
        const cbf::BarrierEvaluation e =
            cbf::evaluate(geometry, state, heading.cos, heading.sin, params_.c1, params_.c2);
        report.h1 = e.h1;
        report.h2 = e.h2;
        report.lgH2 = e.lgH2;
        report.rhs = e.rhs;
        report.gradH1 = e.gradH1;
        // Criticality of a wall: its clearance is a margin, contact is at h1 = -1. Sorting
        // walls by h1 + 1 puts an obstacle's physical violation (h1 < 0) ahead of a wall's
        // clearance violation when the fallback must drop rows.
        insert(m + i, e.h1 + 1.0f, e.lgH2, e.rhs);
    }
    problem.count = n;
}

FilterOutputs SafetyFilter::evaluate(const FilterInputs& in) const {
    FilterOutputs out;
    evaluate(in, out);
    return out;
}

void SafetyFilter::evaluate(const FilterInputs& in, FilterOutputs& out) const { evaluate(in, in.risk, in.riskRate, out); }

void SafetyFilter::evaluate(const FilterInputs& in, float risk, float riskRate, FilterOutputs& out) const {
    // Written in place (no FilterOutputs temporary: 1.3 KB of stack on the MCU). Every scalar
    // is set here; reports beyond barrierCount/wallCount are stale and not part of the result.
    out.u = Vec2f::Zero();
    out.uNom = Vec2f::Zero();
    out.status = FilterStatus::Ok;
    out.qpStatus = qp::Status::Optimal;
    out.barrierCount = 0;
    out.wallCount = 0;
    out.relaxation = Relaxation::None;
    out.inflationScale = 1.0f;
    out.recovering = false;
    out.vCommandMps = 0.0f;
    out.dtS = params_.dtS;
    const control::NominalGains& gains = params_.nominal;

    if (!validInputs(in, risk, riskRate)) {
        // Safe behaviour for bad input: brake within bounds, steer nothing, command a stop.
        out.status = FilterStatus::InvalidInput;
        out.qpStatus = qp::Status::InvalidInput;
        out.u = brakingCommand(in.state, params_.dtS, gains.aMax);
        out.vCommandMps = 0.0f;
        return;
    }

    out.uNom = control::nominalCommand(in.state, in.steerOverride ? in.steerTarget : in.goal, gains);
    RowProblem problem;
    problem.target = out.uNom;
    problem.weight = params_.qpWeight;
    problem.lower = Vec2f(-gains.aMax, -gains.omegaMax);
    problem.upper = Vec2f(gains.aMax, gains.omegaMax);
    std::uint8_t order[kMaxRows];
    assemble(in, risk, riskRate, 1.0f, out, problem, order);

    if (params_.relax && in.mode != BarrierMode::Nominal) {
        // Recovery: inside a barrier (h1 < 0), steer toward the outward normal of the most
        // violated one, turning in place first, then drive out; the rows still filter it.
        const BarrierReport* worst = nullptr;
        for (int i = 0; i < out.barrierCount; ++i) {
            const BarrierReport& b = out.barriers[static_cast<unsigned>(i)];
            if (b.h1 < 0.0f && (worst == nullptr || b.h1 < worst->h1)) worst = &b;
        }
        for (int i = 0; i < out.wallCount; ++i) {
            const BarrierReport& b = out.walls[static_cast<unsigned>(i)];
            if (b.h1 < 0.0f && (worst == nullptr || b.h1 < worst->h1)) worst = &b;
        }
        if (worst != nullptr && worst->gradH1.squaredNorm() > 0.0f) {
            const math::SinCos heading = math::sinCos(in.state.theta);
            const float outward = math::atan2(worst->gradH1.y(), worst->gradH1.x());
            const float headingError = math::wrapAngle(in.state.theta - outward);
            const bool facingOut = headingError < 1.0f && headingError > -1.0f;  // within ~57 deg
            // Moving deeper (dh1/dt < 0): brake; else turn, then drive out.
            const float inward = in.state.v * (worst->gradH1.x() * heading.cos + worst->gradH1.y() * heading.sin);
            const float vTarget = facingOut ? params_.recoverySpeedMps : 0.0f;
            // Brake to a stop within one tick (not beyond: a full -a_max from a creeping speed
            // reverses the robot into whatever is behind it before the next tick can react).
            const float a = inward < 0.0f ? -in.state.v / params_.dtS : -(in.state.v - vTarget) / params_.dtS;
            out.uNom = Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax),
                             math::clampFinite(-2.0f * gains.k2 * headingError, -gains.omegaMax, gains.omegaMax));
            problem.target = out.uNom;
            out.recovering = true;
        }
    }

    if (in.mode == BarrierMode::Nominal) {
        out.u = out.uNom;  // barriers evaluated for telemetry only
        out.vCommandMps = in.state.v + out.u.x() * params_.dtS;
        return;
    }

    qp::Result r = qp::solve(problem, params_.tolerances);
    if (r.status == qp::Status::Infeasible && params_.relax && risk > 0.0f) {
        // Relaxation level 1: the physical sizes (and input bounds) stay hard; the inflated
        // margin gives way, as little as possible: the largest feasible fraction of it.
        assemble(in, risk, riskRate, 0.0f, out, problem, order);
        const qp::Result physical = qp::solve(problem, params_.tolerances);
        if (physical.status == qp::Status::Optimal) {
            float feasibleScale = 0.0f;
            float infeasibleScale = 1.0f;
            qp::Result best = physical;
            for (int k = 0; k < kInflationBisections; ++k) {
                const float mid = 0.5f * (feasibleScale + infeasibleScale);
                assemble(in, risk, riskRate, mid, out, problem, order);
                const qp::Result trial = qp::solve(problem, params_.tolerances);
                if (trial.status == qp::Status::Optimal) {
                    feasibleScale = mid;
                    best = trial;
                } else {
                    infeasibleScale = mid;
                }
            }
            assemble(in, risk, riskRate, feasibleScale, out, problem, order);  // reports match the enforced sizes
            r = best;
            out.relaxation = Relaxation::InflationScaled;
        } else {
            r = physical;  // level 2: even the physical sizes conflict; drop the least critical
        }
    }
    out.qpStatus = r.status;
    out.u = r.u;
    if (r.status == qp::Status::Infeasible) {
        out.status = FilterStatus::Infeasible;
        if (params_.relax) {
            out.relaxation = Relaxation::RowsDropped;
        }
        for (int k = 0; k < problem.count; ++k) {
            if ((r.droppedMask & (1u << static_cast<unsigned>(k))) != 0u) {
                const int barrier = order[k];
                if (barrier < in.obstacleCount) {
                    out.barriers[static_cast<unsigned>(barrier)].dropped = true;
                } else {
                    out.walls[static_cast<unsigned>(barrier - in.obstacleCount)].dropped = true;
                }
            }
        }
    } else if (r.status == qp::Status::InvalidInput) {
        // Only reachable through non-finite barrier rows (e.g. overflow at absurd ranges).
        out.status = FilterStatus::InvalidInput;
        out.u = brakingCommand(in.state, params_.dtS, gains.aMax);
        out.vCommandMps = 0.0f;
        return;
    }
    out.vCommandMps = in.state.v + out.u.x() * params_.dtS;
}

FilterOutputs SafetyFilter::step(const FilterInputs& in) {
    FilterOutputs out;
    step(in, out);
    return out;
}

void SafetyFilter::step(const FilterInputs& in, FilterOutputs& out) {
    evaluate(in, out);
    switch (out.status) {
        case FilterStatus::InvalidInput: bump(faults_.invalidInput); break;
        case FilterStatus::Infeasible: {
            bump(faults_.infeasible);
            std::uint32_t dropped = 0;
            for (int i = 0; i < out.barrierCount; ++i) dropped += out.barriers[static_cast<unsigned>(i)].dropped ? 1u : 0u;
            for (int i = 0; i < out.wallCount; ++i) dropped += out.walls[static_cast<unsigned>(i)].dropped ? 1u : 0u;
            bump(faults_.droppedRows, dropped);
            break;
        }
        case FilterStatus::Ok: break;
    }
    if (out.relaxation == Relaxation::InflationScaled) {
        bump(faults_.inflationScaled);
    }
    if (out.recovering) {
        bump(faults_.recovering);
    }
}

}  // namespace earshot::safety
