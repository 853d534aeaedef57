// SPDX-License-Identifier: MIT
#include "earshot/safety/inflation_governor.hpp"

#include "earshot/math/scalar.hpp"

namespace earshot::safety {
namespace {

// Accept a growth rate only if, with it, the robot is inside every inflating barrier's safe set
// (h1 >= 0 and h2 >= 0 including the time term), the filter stays feasible at full size, and
// the margin at the end of the tick does not reach the robot's position.
[[nodiscard]] bool growthIsSafe(const World& world, FilterInputs probe, float risk, float rate, float dtS,
                                const SafetyFilter& filter, FilterOutputs& scratch) {
    probe.risk = risk;
    probe.riskRate = rate;
    filter.evaluate(world, probe, scratch);
    if (scratch.status != FilterStatus::Ok || scratch.relaxation != Relaxation::None) {
        return false;
    }
    for (const BarrierReport& b : scratch.barriers) {
        if (b.h1 < 0.0f || b.h2 < 0.0f) {
            return false;
        }
    }
    probe.risk = math::clampFinite(risk + rate * dtS, 0.0f, 1.0f);
    probe.riskRate = 0.0f;
    filter.evaluate(world, probe, scratch);
    for (const BarrierReport& b : scratch.barriers) {
        if (b.h1 < 0.0f) {
            return false;
        }
    }
    return true;
}

}  // namespace

RiskCommand InflationGovernor::update(float targetRisk, const World& world, const FilterInputs& inputs,
                                      const SafetyFilter& filter, FilterOutputs& scratch) {
    const float target = math::isFinite(targetRisk) ? math::clampFinite(targetRisk, 0.0f, 1.0f) : 1.0f;
    const float dt = dtS_;
    const float maxStep = params_.maxRiskRatePerS * dt;
    RiskCommand command;
    command.risk = risk_;
    if (target <= risk_) {
        const float next = risk_ - maxStep > target ? risk_ - maxStep : target;
        command.riskRate = (next - risk_) / dt;
        risk_ = next;
        return command;
    }
    const float desiredStep = target - risk_ < maxStep ? target - risk_ : maxStep;
    // Halve the growth until it is safe (bounded: four candidates, then hold).
    float step = desiredStep;
    for (int attempt = 0; attempt < 4; ++attempt, step *= 0.5f) {
        if (growthIsSafe(world, inputs, risk_, step / dt, dt, filter, scratch)) {
            command.riskRate = step / dt;
            command.held = attempt > 0;
            risk_ += step;
            if (risk_ > 1.0f) risk_ = 1.0f;
            return command;
        }
    }
    command.riskRate = 0.0f;
    command.held = true;
    return command;
}

}  // namespace earshot::safety
