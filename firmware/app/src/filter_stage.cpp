// SPDX-License-Identifier: MIT
#include "earshot/app/filter_stage.hpp"

#include "earshot/math/saturate.hpp"
#include "earshot/safety/obstacle_selection.hpp"

namespace earshot::app {
namespace {

/// Barriers this close (h1 below it) and facing the way to the target turn the aim.
constexpr float kTouchingH1 = 0.1f;

/// Cortex-M4 instructions per item of SafetyFilter::work(), and of the rest of a filtered tick
/// (odometry, tracker, route following, resolver, governor, actuation), chosen from measured
/// fw_bench_route ticks to lie on the high side of their cost (docs/navigation.md).
constexpr std::uint32_t kTickBaseInsns = 1500;
constexpr std::uint32_t kMeasureInsns = 210;    ///< one obstacle or wall measured
constexpr std::uint32_t kBuildInsns = 222;      ///< one barrier row built
constexpr std::uint32_t kSolveInsns = 90;       ///< one row through a QP solve
constexpr std::uint32_t kGrowingInsns = 185;    ///< one growing obstacle's time terms
constexpr std::uint32_t kDirectionInsns = 195;  ///< one goal direction computed
constexpr std::uint32_t kEscapeInsns = 3100;    ///< an escape chosen (clearance at both sides)
constexpr std::uint32_t kInsnsPerWorkUnit = 100;

int workUnits(const safety::FilterWork& a, const safety::FilterWork& b, std::uint32_t escapes) {
    // Wrapping differences: the counters only grow.
    const std::uint32_t insns = kTickBaseInsns + kMeasureInsns * (b.shapesMeasured - a.shapesMeasured) +
                                kBuildInsns * (b.rowsBuilt - a.rowsBuilt) +
                                kSolveInsns * (b.rowsSolved - a.rowsSolved) +
                                kGrowingInsns * (b.shapesGrowing - a.shapesGrowing) +
                                kDirectionInsns * (b.directions - a.directions) + kEscapeInsns * escapes;
    const std::uint32_t units = (insns + kInsnsPerWorkUnit - 1u) / kInsnsPerWorkUnit;
    return units < 100000u ? static_cast<int>(units) : 100000;
}

/// If the way to `target` leads into a barrier the robot touches, the aim turned along that
/// barrier (its tangent, on the target's side) is written to `aim` and true is returned.
bool alongBarrier(const UnicycleState& state, const Vec2f& target, const safety::FilterOutputs& reports, Vec2f& aim) {
    const Vec2f p = state.position();
    const Vec2f way = target - p;
    const float distance = way.norm();
    if (!(distance > 1e-3f)) return false;
    const safety::BarrierReport* touching = nullptr;
    int count = 0;
    auto consider = [&](const safety::BarrierReport& b) {
        if (b.h1 < kTouchingH1 && b.gradH1.dot(way) < 0.0f) {
            ++count;
            if (touching == nullptr || b.h1 < touching->h1) touching = &b;
        }
    };
    for (const safety::BarrierReport& b : reports.barriers) consider(b);
    for (const safety::BarrierReport& b : reports.walls) consider(b);
    const float gradNorm = touching != nullptr ? touching->gradH1.norm() : 0.0f;
    if (count != 1 || !(gradNorm > 0.0f)) return false;  // none, or a corner: leave it to the resolver
    const Vec2f n = touching->gradH1 / gradNorm;
    const Vec2f along = way / distance - n * (way.dot(n) / distance);
    const float alongNorm = along.norm();
    if (!(alongNorm > 1e-3f)) return false;
    aim = p + along * (distance / alongNorm);
    return true;
}

}  // namespace

FilterStage::FilterStage(const LoopConfig& config)
    : config_(config),
      filter_(config.filter, config.period),
      governor_(config.governor, config.period),
      resolver_(config.deadlock, config.period) {
    world_.walls = config.walls;
    if (config.obstacles.size() <= safety::kMaxObstacles) {
        for (const safety::Obstacle& o : config.obstacles) {
            (void)world_.obstacles.push(o);
        }
    }
}

void FilterStage::selectObstacles(const UnicycleState& state, float risk) {
    if (config_.obstacles.size() > safety::kMaxObstacles) {
        // More obstacles than the filter holds: the most critical at the full target margin
        // are kept, the others counted.
        dropped_ = safety::selectMostCritical(config_.obstacles.data(), config_.obstacles.size(), state.position(),
                                              risk, world_.obstacles);
        if (dropped_ > 0) {
            math::saturatingAdd(faults_.obstaclesDropped);
        }
    }
}

void FilterStage::run(const UnicycleState& state, const Vec2f& waypoint, const Vec2f& aim, bool stop, bool hold,
                      float risk, safety::FilterOutputs& outputs) {
    const safety::FilterWork workBefore = filter_.work();
    const std::uint32_t escapesBefore = resolver_.escapes();
    inputs_.state = state;
    // The ellipses point at the aim along a route; while holding, at the waypoint (a fixed
    // point: the hold's aim moves with the robot, and a barrier that turned with it each tick
    // would not be the one the filter's condition assumes).
    inputs_.goal = config_.planRoutes && !hold ? aim : waypoint;
    inputs_.stopAtGoal = stop;
    inputs_.steerOverride = false;
    inputs_.externalNominal = false;
    selectObstacles(state, risk);
    if (config_.resolveDeadlocks) {
        // Uses last tick's barrier reports; only the nominal command's target changes.
        inputs_.steerTarget = resolver_.update(world_, inputs_, outputs, config_.reachToleranceM);
        inputs_.steerOverride = resolver_.escaping();
        inputs_.stopAtGoal = stop && !inputs_.steerOverride;
    }
    if (config_.planRoutes && !inputs_.steerOverride) {
        // Along a route the aim may lie just beyond a barrier the robot is touching; aiming
        // along the barrier instead keeps the robot moving (at v = 0 a barrier cannot steer).
        inputs_.steerTarget = aim;
        inputs_.steerOverride = true;
        Vec2f along;
        if (!hold && alongBarrier(state, aim, outputs, along)) {
            inputs_.steerTarget = along;
        }
    }
    filterTick(risk, outputs);
    lastWork_ = workUnits(workBefore, filter_.work(), resolver_.escapes() - escapesBefore);
    countStatus(outputs);
}

void FilterStage::runExternal(const UnicycleState& state, const Vec2f& alignGoal, const Vec2f& uNom, float risk,
                              safety::FilterOutputs& outputs) {
    const safety::FilterWork workBefore = filter_.work();
    inputs_.state = state;
    inputs_.goal = alignGoal;
    inputs_.stopAtGoal = false;
    inputs_.steerOverride = false;
    inputs_.externalNominal = true;
    inputs_.nominal = uNom;
    selectObstacles(state, risk);
    filterTick(risk, outputs);
    lastWork_ = workUnits(workBefore, filter_.work(), 0u);
    countStatus(outputs);
}

void FilterStage::filterTick(float risk, safety::FilterOutputs& outputs) {
    if (config_.governInflation) {
        const safety::RiskCommand governed = governor_.update(risk, world_, inputs_, filter_, outputs);
        inputs_.risk = governed.risk;
        // Growth enters the constraint as a time term; shrinking does not: the margin is held
        // static for the tick (it only gets smaller, so that is conservative). Letting the
        // robot close in at the shrink rate fails when the ramp stops.
        inputs_.riskRate = governed.riskRate > 0.0f ? governed.riskRate : 0.0f;
        if (governed.evaluated && inputs_.riskRate == governed.riskRate) {
            filter_.record(outputs);  // the accepted probe is this step: not evaluated twice
        } else {
            // A rejected probe was measured at this tick's sizes: its measures serve the step.
            filter_.stepAfterProbe(world_, inputs_, outputs);
        }
    } else {
        inputs_.risk = risk;
        inputs_.riskRate = 0.0f;
        filter_.step(world_, inputs_, outputs);
    }
}

void FilterStage::countStatus(const safety::FilterOutputs& outputs) {
    if (outputs.status == safety::FilterStatus::InvalidInput) {
        math::saturatingAdd(faults_.invalid);
    } else if (outputs.status == safety::FilterStatus::Infeasible) {
        math::saturatingAdd(faults_.infeasible);
    }
}

}  // namespace earshot::app
