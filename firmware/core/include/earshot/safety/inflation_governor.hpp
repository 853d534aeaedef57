// SPDX-License-Identifier: MIT
#pragma once
// Safe risk inflation: turns the detector's 0/1 risk into an inflation that changes at a bounded
// rate and only grows while the robot stays inside the growing barrier's safe set, so switching
// the jackhammer on never makes the filter infeasible for a safe robot nor puts it inside the
// inflated margin (docs/safety.md).
#include "earshot/safety/filter_inputs.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::safety {

struct GovernorParams {
    float maxRiskRatePerS = 2.0f;  ///< |dz/dt| bound: 0 -> 1 in 0.5 s
};

/// What to feed SafetyFilter this tick: FilterInputs::risk and ::riskRate.
struct RiskCommand {
    float risk = 0.0f;
    float riskRate = 0.0f;
    bool held = false;  ///< growth slowed or stopped because the robot is too close
    /// The probe of this growth is in `scratch` (update()): exactly SafetyFilter::evaluate of
    /// the inputs with this risk and riskRate, so the caller may record() it as the tick's step.
    bool evaluated = false;
};

class InflationGovernor {
public:
    explicit InflationGovernor(const GovernorParams& params = GovernorParams{}, ControlPeriod period = ControlPeriod{})
        : params_(params), dtS_(period.seconds()) {}

    /// targetRisk: the detector's z (0 or 1; clamped to [0, 1], NaN counts as 1: assume risk).
    /// inputs: this tick's filter inputs (risk fields ignored). While the target is above the
    /// risk, probes one growth rate per call with the filter (one SafetyFilter::probe(), which
    /// stops as soon as it cannot be accepted, into `scratch`, the loop's output buffer; a rejected
    /// probe leaves its barrier measures for SafetyFilter::stepAfterProbe): the full step first, halved after each
    /// rejected probe down to an eighth, then back to the full step once one is accepted; a
    /// rejected probe holds the risk for that tick. Shrinking is always allowed.
    RiskCommand update(float targetRisk, const World& world, const FilterInputs& inputs, const SafetyFilter& filter,
                       FilterOutputs& scratch);

    [[nodiscard]] float risk() const { return risk_; }
    void reset(float risk = 0.0f) { risk_ = risk; }

private:
    GovernorParams params_;
    float dtS_;
    float risk_ = 0.0f;
    int halvings_ = 0;  ///< the next probe is the full step / 2^halvings_
};

}  // namespace earshot::safety
