// SPDX-License-Identifier: MIT
#pragma once
// SafetyFilter::step: the one call the control loop makes per tick. Pure: no clock, no I/O.
// It stays as close as possible to the nominal command while every barrier condition of the
// World holds, solving the 2-variable QP in closed form (docs/math.md, docs/safety.md).
#include <cstdint>

#include "earshot/safety/barrier_rows.hpp"
#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/filter_params.hpp"
#include "earshot/safety/world.hpp"
#include "earshot/timing/control_period.hpp"

namespace earshot::safety {

/// Cumulative fault counters (saturating).
struct FilterFaults {
    std::uint32_t invalidInput = 0;
    std::uint32_t infeasible = 0;
    std::uint32_t droppedRows = 0;
    std::uint32_t inflationScaled = 0;  ///< ticks the relaxation chain scaled the inflation down
    std::uint32_t recovering = 0;       ///< ticks spent recovering from inside a barrier
    /// Paper modes (relax off): ticks commanded by the physical fallback (physical_fallback.hpp).
    /// Its infeasible ticks are also in `infeasible`; it drops no rows.
    std::uint32_t physicalFallback = 0;
};

/// What the filter's evaluations have done since it was made (wrapping counters): a
/// deterministic measure of its cost, for a caller that shares a tick's time with it (the route
/// stage plans in what the filter leaves of a tick, docs/navigation.md).
struct FilterWork {
    std::uint32_t shapesMeasured = 0;  ///< obstacles and walls measured, or shaped (obstacleShape)
    std::uint32_t rowsBuilt = 0;       ///< barrier rows built from measures
    std::uint32_t rowsSolved = 0;      ///< rows over all QP solves
    std::uint32_t shapesGrowing = 0;   ///< of those measured, obstacles with a growing margin (time terms)
    std::uint32_t directions = 0;      ///< goal directions computed (not found in the memo)
};

class SafetyFilter {
public:
    explicit SafetyFilter(const FilterParams& params = FilterParams{}, ControlPeriod period = ControlPeriod{});

    /// One control tick, written into `outputs` in place (no 1.3 KB temporary on the MCU).
    /// With relax off, a tick commanded by the physical fallback latches it: the next ticks keep
    /// it while the robot is inside a barrier (docs/safety.md, "The paper modes' fallback").
    /// Invalid input (any non-finite field, non-positive radius or clearance, negative dBase,
    /// risk outside [0, 1] or NaN, an unknown mode) gives status InvalidInput and the braking
    /// command a = clamp(-v/dt) (0 if v is not finite), omega = 0, vCommand = 0, and is counted.
    void step(const World& world, const FilterInputs& inputs, FilterOutputs& outputs);

    /// The same computation without touching the fault counters or the fallback latch
    /// (look-ahead, e.g. the inflation governor probing a candidate rate on a copy of the inputs).
    void evaluate(const World& world, const FilterInputs& inputs, FilterOutputs& outputs) const;
    /// Takes an evaluate() result as this tick's step (counts its faults, keeps the fallback's
    /// state): step() is evaluate() then record(). For a caller that already evaluated the
    /// inputs it will use (InflationGovernor's accepted probe), so they are not evaluated twice.
    void record(const FilterOutputs& outputs);
    /// evaluate() for a candidate the caller takes only if it is clean: status Ok, relaxation
    /// None, and every obstacle barrier with h1 >= 0 and h2 >= 0 (the inflation governor's
    /// growth probe). Returns whether it is. When true, `outputs` are exactly evaluate()'s;
    /// when false they are partial and not a command: the probe stops at the first sign of a
    /// rejection, so neither the relaxation chain nor a fallback is run for it.
    [[nodiscard]] bool probe(const World& world, const FilterInputs& inputs, FilterOutputs& outputs) const;
    /// step() for the held tick after a rejected probe(): when `world` is the World that probe()
    /// was given, unchanged since (the caller's promise: the loop's own World), and the inputs
    /// are the probe's at riskRate 0, the probe's barrier measures (shapes, geometry) are used
    /// again instead of being taken a second time. The result is step()'s, bit for bit; with any
    /// other inputs this is step().
    void stepAfterProbe(const World& world, const FilterInputs& inputs, FilterOutputs& outputs);

    /// obstacleBarrier() of obstacle slot `slot` (its index in the World) with this filter's
    /// parameters, at inflation `inflationM`, aligned to `goal`: the shape evaluate() gives it.
    [[nodiscard]] ObstacleBarrier obstacleShape(int slot, const Obstacle& obstacle, float inflationM,
                                                const Vec2f& goal) const;

    [[nodiscard]] const FilterParams& params() const { return params_; }
    [[nodiscard]] ControlPeriod period() const { return period_; }
    [[nodiscard]] const FilterFaults& faults() const { return faults_; }
    [[nodiscard]] FilterWork work() const {
        FilterWork w = work_;
        w.directions = memo_.computed();
        return w;
    }
    /// True when the last step() was commanded by the paper modes' physical fallback.
    [[nodiscard]] bool fallbackEngaged() const { return fallbackEngaged_; }

private:
    /// evaluate(); with `probing`, returns false as soon as the result cannot be clean (probe());
    /// with `reuseMeasures`, the barrier measures are the last probe's (stepAfterProbe()).
    bool run(const World& world, const FilterInputs& inputs, FilterOutputs& outputs, bool probing,
             bool reuseMeasures) const;

    /// What the last probe measured its barriers for (stepAfterProbe()).
    struct ProbedInputs {
        bool valid = false;
        const World* world = nullptr;
        FilterInputs inputs{};
        math::SinCos heading{0.0f, 1.0f};  ///< math::sinCos of the last measured run's heading
    };

    FilterParams params_;
    ControlPeriod period_;
    float dtS_;
    FilterFaults faults_{};
    bool fallbackEngaged_ = false;
    /// The goal directions of the ellipses and the walls, computed once while they stay the
    /// same. A memo of pure functions: every result is bit for bit the one computed in full, so
    /// evaluate() and probe() stay free of side effects on their results.
    mutable DirectionMemo memo_;
    /// Scratch for the barrier measures of one evaluation (1.3 KB: static, not on the stack),
    /// and what a probe took them for.
    mutable BarrierMeasures measures_;
    mutable ProbedInputs probed_;
    mutable RowProblem problem_;
    mutable FilterWork work_;
};

}  // namespace earshot::safety
