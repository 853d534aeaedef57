// SPDX-License-Identifier: MIT
#include "earshot/safety/safety_filter.hpp"

#include <cstring>

#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/safety/barrier_rows.hpp"
#include "earshot/safety/braking.hpp"
#include "earshot/safety/physical_fallback.hpp"
#include "earshot/safety/recovery.hpp"
#include "earshot/safety/relaxation.hpp"

namespace earshot::safety {
namespace {

[[nodiscard]] bool validInputs(const World& world, const FilterInputs& in, BarrierMode mode) {
    if (!math::isFinite(in.state) || !math::isFinite(in.goal) || !math::isFinite(in.steerTarget) ||
        !math::isFinite(in.risk) || in.risk < 0.0f || in.risk > 1.0f || !math::isFinite(in.riskRate) ||
        (in.externalNominal && !math::isFinite(in.nominal))) {
        return false;
    }
    for (const Obstacle& o : world.obstacles) {
        if (!math::isFinite(o.center) || !math::isFinite(o.radiusM) || !math::isFinite(o.dBaseM) ||
            !(o.radiusM > 0.0f) || o.dBaseM < 0.0f) {
            return false;
        }
    }
    for (const Wall& w : world.walls) {
        if (!math::isFinite(w.a) || !math::isFinite(w.b) || !math::isFinite(w.clearanceM) || !(w.clearanceM > 0.0f)) {
            return false;
        }
    }
    return mode == BarrierMode::Nominal || mode == BarrierMode::Circular || mode == BarrierMode::Elliptical;
}

/// Shapes' worth of measuring that the physical fallback's command (its rays and retreat
/// headings) or its approach test (kFallbackSamples points) takes, for FilterWork.
constexpr std::uint32_t kFallbackWork = 1u + static_cast<std::uint32_t>(kFallbackSamples);

void markDropped(const qp::Result& r, int rows, const RowOrder& order, FilterOutputs& out) {
    const int obstacles = out.barriers.size();
    for (int k = 0; k < rows; ++k) {
        if ((r.droppedMask & (1u << static_cast<unsigned>(k))) != 0u) {
            int barrier = order[static_cast<unsigned>(k)];
            barrier = barrier >= kGuardRow ? barrier - kGuardRow : barrier;  // a guard: its obstacle
            if (barrier < obstacles) {
                out.barriers[barrier].dropped = true;
            } else {
                out.walls[barrier - obstacles].dropped = true;
            }
        }
    }
}

}  // namespace

SafetyFilter::SafetyFilter(const FilterParams& params, ControlPeriod period)
    : params_(params), period_(period), dtS_(period.seconds()) {}

void SafetyFilter::evaluate(const World& world, const FilterInputs& in, FilterOutputs& out) const {
    (void)run(world, in, out, false, false);
}

bool SafetyFilter::probe(const World& world, const FilterInputs& in, FilterOutputs& out) const {
    if (!run(world, in, out, true, false) || out.status != FilterStatus::Ok || out.relaxation != Relaxation::None) {
        return false;
    }
    for (const BarrierReport& b : out.barriers) {
        if (b.h1 < 0.0f || b.h2 < 0.0f) {
            return false;
        }
    }
    return true;
}

namespace {

[[nodiscard]] bool sameBits(float a, float b) {
    std::uint32_t x;
    std::uint32_t y;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
}

}  // namespace

void SafetyFilter::stepAfterProbe(const World& world, const FilterInputs& in, FilterOutputs& out) {
    // Every input but the rate, bit for bit: the probe validated them and measured for them.
    const FilterInputs& p = probed_.inputs;
    const bool reuse =
        probed_.valid && probed_.world == &world && world.obstacles.size() == measures_.obstacles &&
        world.walls.size() == measures_.walls && in.riskRate == 0.0f && sameBits(in.state.x, p.state.x) &&
        sameBits(in.state.y, p.state.y) && sameBits(in.state.v, p.state.v) && sameBits(in.state.theta, p.state.theta) &&
        sameBits(in.goal.x(), p.goal.x()) && sameBits(in.goal.y(), p.goal.y()) &&
        sameBits(in.steerTarget.x(), p.steerTarget.x()) && sameBits(in.steerTarget.y(), p.steerTarget.y()) &&
        in.steerOverride == p.steerOverride && in.stopAtGoal == p.stopAtGoal && sameBits(in.risk, p.risk);
    (void)run(world, in, out, false, reuse);
    record(out);
}

bool SafetyFilter::run(const World& world, const FilterInputs& in, FilterOutputs& out, bool probing,
                       bool reuseMeasures) const {
    // Written in place (no FilterOutputs temporary: 1.3 KB of stack on the MCU). Every scalar
    // is set here; reports beyond the barrier counts are stale and not part of the result.
    resetOutputs(out, dtS_);
    const auto shapes = static_cast<std::uint32_t>(world.obstacles.size() + world.walls.size());
    probed_.valid = false;  // measures serve only the run right after their probe
    const control::NominalGains& gains = params_.nominal;

    // A reused probe's inputs were validated by the probe (they differ in riskRate = 0 only).
    if (!reuseMeasures && !validInputs(world, in, params_.mode)) {
        // Safe behaviour for bad input: brake within bounds, steer nothing, command a stop.
        out.status = FilterStatus::InvalidInput;
        out.qpStatus = qp::Status::InvalidInput;
        out.u = brakingCommand(in.state.v, dtS_, gains.aMax);
        return false;
    }

    out.uNom = in.externalNominal ? Vec2f(math::clampFinite(in.nominal.x(), -gains.aMax, gains.aMax),
                                          math::clampFinite(in.nominal.y(), -gains.omegaMax, gains.omegaMax))
                                  : control::nominalFor(in.state, in.steerOverride ? in.steerTarget : in.goal, gains,
                                                        control::TargetKind{in.stopAtGoal, dtS_});
    // The problem lives in the filter (static storage): no 24-row value-initialisation per run;
    // every field it uses is set here and by the assembly.
    RowProblem& problem = problem_;
    problem.target = out.uNom;
    problem.weight = params_.qpWeight;
    problem.lower = Vec2f(-gains.aMax, -gains.omegaMax);
    problem.upper = Vec2f(gains.aMax, gains.omegaMax);
    RowOrder order;
    // The measures (shapes and geometry) of a rejected probe serve the held step that follows
    // it: the same sizes at rate 0, whose geometry is the static part of the probe's.
    // The heading's sin and cos, once per run (a probe's serve its held step: same heading).
    if (!reuseMeasures) {
        measureBarriers(params_, world, in, 1.0f, memo_, measures_);
        work_.shapesMeasured += shapes;
        work_.shapesGrowing += in.riskRate > 0.0f ? static_cast<std::uint32_t>(world.obstacles.size()) : 0u;
        probed_.heading = math::sinCos(in.state.theta);
    }
    const math::SinCos heading = probed_.heading;
    if (probing) {
        probed_.valid = true;
        probed_.world = &world;
        probed_.inputs = in;
        if (!measuresInsideSafeSets(params_, in, heading, measures_)) {
            return false;  // a probe the caller rejects: no row, no QP
        }
    }
    buildBarrierRows(params_, world, in, heading, 1.0f, measures_, out, problem, order);
    work_.rowsBuilt += shapes;

    if (params_.relax && params_.mode != BarrierMode::Nominal) {
        Vec2f recovery;
        if (recoveryCommand(params_, out, in.state, dtS_, recovery)) {
            out.uNom = recovery;
            problem.target = out.uNom;
            out.recovering = true;
        }
    }

    if (params_.mode == BarrierMode::Nominal) {
        out.u = out.uNom;  // barriers evaluated for telemetry only
        out.vCommandMps = in.state.v + out.u.x() * dtS_;
        return true;
    }

    qp::Result r = qp::solve(problem, params_.tolerances);
    work_.rowsSolved += static_cast<std::uint32_t>(problem.count);
    if (probing && r.status != qp::Status::Optimal) {
        out.qpStatus = r.status;
        out.status = FilterStatus::Infeasible;
        return false;  // a probe the caller rejects: no relaxation chain, no fallback
    }
    if (r.status == qp::Status::Infeasible && params_.relax && in.risk > 0.0f) {
        r = relaxInflation(params_, world, in, out, problem, order, memo_, measures_);
        // At most every bisection and the physical level, each measured, built and solved.
        work_.shapesMeasured += shapes * static_cast<std::uint32_t>(kInflationBisections + 2);
        work_.rowsBuilt += shapes * static_cast<std::uint32_t>(kInflationBisections + 2);
        work_.rowsSolved += shapes * static_cast<std::uint32_t>(kInflationBisections + 1);
    }
    if (r.status == qp::Status::Infeasible && params_.relax) {
        // The last levels of the chain never drop a row. Elliptical: the physical circles
        // (an ellipse is larger than its obstacle). Then the physical fallback's motions.
        if (params_.mode == BarrierMode::Elliptical) {
            FilterParams circles = params_;
            circles.mode = BarrierMode::Circular;
            assembleBarrierRows(circles, world, in, 0.0f, out, problem, order, memo_, measures_);
            const qp::Result physical = qp::solve(problem, params_.tolerances);
            work_.shapesMeasured += shapes;
            work_.rowsBuilt += shapes;
            work_.rowsSolved += static_cast<std::uint32_t>(problem.count);
            if (physical.status == qp::Status::Optimal) {
                out.qpStatus = physical.status;
                out.status = FilterStatus::Infeasible;
                out.relaxation = Relaxation::PhysicalCircles;
                out.u = physical.u;
                out.vCommandMps = in.state.v + out.u.x() * dtS_;
                return true;
            }
        }
        if (r.status != qp::Status::InvalidInput) {
            out.qpStatus = r.status;
            out.status = FilterStatus::Infeasible;
            out.relaxation = Relaxation::PhysicalFallback;
            out.u = physicalFallbackCommand(world, in.state, params_, dtS_);
            work_.shapesMeasured += shapes * kFallbackWork;
            out.vCommandMps = in.state.v + out.u.x() * dtS_;
            return true;
        }
    }
    out.qpStatus = r.status;
    out.u = r.u;
    if (!params_.relax) {
        work_.shapesMeasured += shapes * kFallbackWork;  // the approach test below, at most
    }
    if (!params_.relax && r.status != qp::Status::InvalidInput &&
        (r.status == qp::Status::Infeasible ||
         ((insideOwnBarrier(out) || closingOutsideSafeSet(out, params_.c1)) &&
          (fallbackEngaged_ || approachesPhysical(world, in.state, r.u, dtS_))))) {
        // The paper modes' fallback: no dropped rows, only motions that never bring the robot
        // closer to a physical radius except while braking straight (docs/safety.md). Once
        // engaged it holds until the robot is outside every barrier and the QP is feasible.
        out.status = r.status == qp::Status::Infeasible ? FilterStatus::Infeasible : FilterStatus::Ok;
        out.relaxation = Relaxation::PhysicalFallback;
        out.u = physicalFallbackCommand(world, in.state, params_, dtS_);
        work_.shapesMeasured += shapes * kFallbackWork;
        out.vCommandMps = in.state.v + out.u.x() * dtS_;
        return true;
    }
    if (r.status == qp::Status::Infeasible) {
        out.status = FilterStatus::Infeasible;
        if (params_.relax) {
            out.relaxation = Relaxation::RowsDropped;
        }
        markDropped(r, problem.count, order, out);
    } else if (r.status == qp::Status::InvalidInput) {
        // Only reachable through non-finite barrier rows (e.g. overflow at absurd ranges).
        out.status = FilterStatus::InvalidInput;
        out.u = brakingCommand(in.state.v, dtS_, gains.aMax);
        out.vCommandMps = 0.0f;
        return true;
    }
    out.vCommandMps = in.state.v + out.u.x() * dtS_;
    return true;
}

ObstacleBarrier SafetyFilter::obstacleShape(int slot, const Obstacle& obstacle, float inflationM,
                                            const Vec2f& goal) const {
    ++work_.shapesMeasured;
    const GoalDirection none;
    const GoalDirection& toGoal =
        params_.mode == BarrierMode::Elliptical ? memo_.obstacle(slot, obstacle.center, goal) : none;
    return obstacleBarrier(obstacle, params_.mode, inflationM, params_.aspect, toGoal, params_.goalClearanceM,
                           params_.majorCapM);
}

void SafetyFilter::step(const World& world, const FilterInputs& in, FilterOutputs& out) {
    evaluate(world, in, out);
    record(out);
}

void SafetyFilter::record(const FilterOutputs& out) {
    fallbackEngaged_ = out.relaxation == Relaxation::PhysicalFallback;
    if (fallbackEngaged_) {
        math::saturatingAdd(faults_.physicalFallback);
    }
    switch (out.status) {
        case FilterStatus::InvalidInput: math::saturatingAdd(faults_.invalidInput); break;
        case FilterStatus::Infeasible: {
            math::saturatingAdd(faults_.infeasible);
            std::uint32_t dropped = 0;
            for (const BarrierReport& b : out.barriers) dropped += b.dropped ? 1u : 0u;
            for (const BarrierReport& b : out.walls) dropped += b.dropped ? 1u : 0u;
            math::saturatingAdd(faults_.droppedRows, dropped);
            break;
        }
        case FilterStatus::Ok: break;
    }
    if (out.relaxation == Relaxation::InflationScaled) {
        math::saturatingAdd(faults_.inflationScaled);
    }
    if (out.recovering) {
        math::saturatingAdd(faults_.recovering);
    }
}

}  // namespace earshot::safety
