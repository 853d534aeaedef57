// SPDX-License-Identifier: MIT
#include "earshot/safety/safety_filter.hpp"

#include <cstdint>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::safety {
namespace {

void bump(std::uint32_t& counter, std::uint32_t by = 1u) {
    counter = (counter > UINT32_MAX - by) ? UINT32_MAX : counter + by;
}

[[nodiscard]] bool validInputs(const FilterInputs& in) {
    if (in.obstacleCount < 0 || in.obstacleCount > kMaxObstacles) {
        return false;
    }
    if (!math::isFinite(in.state) || !math::isFinite(in.goal) || !math::isFinite(in.risk) || in.risk < 0.0f ||
        in.risk > 1.0f) {
        return false;
    }
    for (int i = 0; i < in.obstacleCount; ++i) {
        const Obstacle& o = in.obstacles[static_cast<unsigned>(i)];
        if (!math::isFinite(o.center) || !math::isFinite(o.radiusM) || !math::isFinite(o.dBaseM) ||
            !(o.radiusM > 0.0f) || o.dBaseM < 0.0f) {
            return false;
        }
    }
    return in.mode == BarrierMode::Nominal || in.mode == BarrierMode::Circular ||
           in.mode == BarrierMode::Elliptical;
}

}  // namespace

SafetyFilter::SafetyFilter(const FilterParams& params) : params_(params) {}

cbf::QuadraticBarrier SafetyFilter::barrierFor(const Obstacle& obstacle, BarrierMode mode, float inflationM,
                                               float aspect, const Vec2f& goal, float* semiMajorM,
                                               float* semiMinorM, float* phiRad) {
    const float minor = obstacle.radiusM + inflationM;
    if (mode != BarrierMode::Elliptical) {
        *semiMajorM = minor;
        *semiMinorM = minor;
        *phiRad = 0.0f;
        return cbf::makeCircle(obstacle.center, minor);
    }
    // Goal-aligned: the major axis points from the obstacle to the robot's current target.
    const float major = aspect * obstacle.radiusM + inflationM;
    const float phi = math::atan2(goal.y() - obstacle.center.y(), goal.x() - obstacle.center.x());
    *semiMajorM = major;
    *semiMinorM = minor;
    *phiRad = phi;
    return cbf::makeEllipse(obstacle.center, major, minor, phi);
}

FilterOutputs SafetyFilter::step(const FilterInputs& in) {
    FilterOutputs out;
    out.dtS = params_.dtS;
    const control::NominalGains& gains = params_.nominal;

    if (!validInputs(in)) {
        // Safe behaviour for bad input: brake within bounds, steer nothing, command a stop.
        bump(faults_.invalidInput);
        out.status = FilterStatus::InvalidInput;
        out.qpStatus = qp::Status::InvalidInput;
        const float v = in.state.v;
        const float brake = math::isFinite(v) && params_.dtS > 0.0f ? -v / params_.dtS : 0.0f;
        out.u = Vec2f(math::clampFinite(brake, -gains.aMax, gains.aMax), 0.0f);
        out.uNom = Vec2f::Zero();
        out.vCommandMps = 0.0f;
        return out;
    }

    out.uNom = control::nominalCommand(in.state, in.goal, gains);
    const math::SinCos heading = math::sinCos(in.state.theta);

    qp::Problem problem;
    problem.target = out.uNom;
    problem.weight = params_.qpWeight;
    problem.lower = Vec2f(-gains.aMax, -gains.omegaMax);
    problem.upper = Vec2f(gains.aMax, gains.omegaMax);

    // Rows in order of criticality (smallest h1 first), so the infeasible fallback drops the
    // least critical barriers. Insertion sort: m <= 16, bounded.
    int order[kMaxObstacles];
    const int m = in.obstacleCount;
    out.barrierCount = m;
    for (int i = 0; i < m; ++i) {
        const Obstacle& o = in.obstacles[static_cast<unsigned>(i)];
        BarrierReport& report = out.barriers[static_cast<unsigned>(i)];
        const cbf::QuadraticBarrier barrier =
            barrierFor(o, in.mode, o.dBaseM * in.risk, params_.aspect, in.goal, &report.semiMajorM,
                       &report.semiMinorM, &report.phiRad);
        const cbf::BarrierEvaluation e =
            cbf::evaluate(barrier, in.state, heading.cos, heading.sin, params_.c1, params_.c2);
        report.h1 = e.h1;
        report.h2 = e.h2;
        report.lgH2 = e.lgH2;
        report.rhs = e.rhs;
        int k = i;
        while (k > 0 && out.barriers[static_cast<unsigned>(order[k - 1])].h1 > e.h1) {
            order[k] = order[k - 1];
            --k;
        }
        order[k] = i;
    }

    if (in.mode == BarrierMode::Nominal) {
        out.u = out.uNom;
    } else {
        problem.count = m;
        for (int k = 0; k < m; ++k) {
            const BarrierReport& report = out.barriers[static_cast<unsigned>(order[k])];
            problem.rows[static_cast<unsigned>(k)] = qp::HalfPlane{report.lgH2, report.rhs};
        }
        const qp::Result r = qp::solve(problem, params_.tolerances);
        out.qpStatus = r.status;
        out.u = r.u;
        if (r.status == qp::Status::Infeasible) {
            out.status = FilterStatus::Infeasible;
            bump(faults_.infeasible);
            bump(faults_.droppedRows, static_cast<std::uint32_t>(r.dropped));
            for (int k = 0; k < m; ++k) {
                if ((r.droppedMask & (1u << static_cast<unsigned>(k))) != 0u) {
                    out.barriers[static_cast<unsigned>(order[k])].dropped = true;
                }
            }
        } else if (r.status == qp::Status::InvalidInput) {
            // Only reachable through non-finite barrier rows (e.g. overflow at absurd ranges).
            bump(faults_.invalidInput);
            out.status = FilterStatus::InvalidInput;
            const float brake = params_.dtS > 0.0f ? -in.state.v / params_.dtS : 0.0f;
            out.u = Vec2f(math::clampFinite(brake, -gains.aMax, gains.aMax), 0.0f);
            out.vCommandMps = 0.0f;
            return out;
        }
    }
    out.vCommandMps = in.state.v + out.u.x() * params_.dtS;
    return out;
}

}  // namespace earshot::safety
