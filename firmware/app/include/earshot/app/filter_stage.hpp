// SPDX-License-Identifier: MIT
#pragma once
// The filter stage of a tick: picks the obstacles the filter can hold, lets the deadlock
// resolver choose the steering target and the inflation governor the enforced risk, then runs
// SafetyFilter::step. Owns the filter's World and per-tick inputs; counts the filter's faults.
#include <cstdint>

#include "earshot/app/loop_config.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/deadlock_resolver.hpp"
#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::app {

/// Counted filter-stage faults (saturating).
struct FilterStageFaults {
    std::uint32_t invalid = 0;           ///< SafetyFilter reported InvalidInput (it braked)
    std::uint32_t infeasible = 0;        ///< QP infeasible (rows dropped, see qp::Result)
    std::uint32_t obstaclesDropped = 0;  ///< ticks that left obstacles out (world > capacity)
};

class FilterStage {
public:
    /// Keeps a reference to `config` (owned by the ControlLoop), which must outlive the stage.
    explicit FilterStage(const LoopConfig& config);

    /// One filtered tick toward `waypoint` at risk z in [0, 1]. `outputs` holds last tick's
    /// result on entry (the resolver reads its barrier reports) and this tick's on return.
    /// `aim` is where the nominal command steers (a route point, or the waypoint itself); the
    /// goal-aligned ellipses point at the waypoint. `stop`: the aim is the final goal (the
    /// scheduled nominal law stops there). `hold`: the aim is a stopping point while a route is
    /// planned, and the ellipses point at the waypoint.
    void run(const UnicycleState& state, const Vec2f& waypoint, const Vec2f& aim, bool stop, bool hold, float risk,
             safety::FilterOutputs& outputs);

    /// One filtered tick that stays closest to an external nominal command `uNom` = (a, omega)
    /// (ExternalNominal). `alignGoal` aligns the ellipses (a fixed point; unused by circles).
    /// No resolver and no route aim: the external planner owns where the robot goes.
    void runExternal(const UnicycleState& state, const Vec2f& alignGoal, const Vec2f& uNom, float risk,
                     safety::FilterOutputs& outputs);

    [[nodiscard]] const safety::SafetyFilter& filter() const { return filter_; }
    [[nodiscard]] const safety::InflationGovernor& governor() const { return governor_; }
    [[nodiscard]] const safety::DeadlockResolver& resolver() const { return resolver_; }
    [[nodiscard]] const safety::World& world() const { return world_; }
    /// The risk the filter enforced last tick (the governed one when governInflation is on).
    [[nodiscard]] float enforcedRisk() const { return inputs_.risk; }
    [[nodiscard]] float enforcedRiskRate() const { return inputs_.riskRate; }
    /// Obstacles left out last tick (world larger than the filter's capacity).
    [[nodiscard]] int droppedObstacles() const { return dropped_; }
    [[nodiscard]] const FilterStageFaults& faults() const { return faults_; }
    /// An estimate, on the high side, of last run()'s cost in work units (about 100 Cortex-M4 instructions
    /// each, as the route planner's), from what the filter did (SafetyFilter::work()) and
    /// whether the resolver started an escape: deterministic, so host and MCU agree.
    [[nodiscard]] int lastWork() const { return lastWork_; }

private:
    /// The risk (governed or raw) and the filter step for the inputs set by run() or runExternal().
    void filterTick(float risk, safety::FilterOutputs& outputs);
    /// Keeps the most critical obstacles when the world exceeds the filter's capacity.
    void selectObstacles(const UnicycleState& state, float risk);
    void countStatus(const safety::FilterOutputs& outputs);

    const LoopConfig& config_;
    safety::SafetyFilter filter_;
    safety::InflationGovernor governor_;
    safety::DeadlockResolver resolver_;
    safety::World world_;
    safety::FilterInputs inputs_{};
    FilterStageFaults faults_{};
    int dropped_ = 0;
    int lastWork_ = 0;
};

}  // namespace earshot::app
