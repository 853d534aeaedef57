// SPDX-License-Identifier: MIT
#pragma once
// SafetyFilter::step: the one call the control loop makes per tick. Pure: no clock, no I/O.
// It stays as close as possible to the nominal command while every barrier condition of the
// World holds, solving the 2-variable QP in closed form (docs/math.md, docs/safety.md).
#include <cstdint>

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

    [[nodiscard]] const FilterParams& params() const { return params_; }
    [[nodiscard]] ControlPeriod period() const { return period_; }
    [[nodiscard]] const FilterFaults& faults() const { return faults_; }
    /// True when the last step() was commanded by the paper modes' physical fallback.
    [[nodiscard]] bool fallbackEngaged() const { return fallbackEngaged_; }

private:
    /// evaluate(); with `probing`, returns false as soon as the result cannot be clean (probe()).
    bool run(const World& world, const FilterInputs& inputs, FilterOutputs& outputs, bool probing) const;

    FilterParams params_;
    ControlPeriod period_;
    float dtS_;
    FilterFaults faults_{};
    bool fallbackEngaged_ = false;
};

}  // namespace earshot::safety
