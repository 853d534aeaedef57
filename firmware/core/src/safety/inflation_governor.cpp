// SPDX-License-Identifier: MIT
#include "earshot/safety/inflation_governor.hpp"

#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/safety/barrier_rows.hpp"

namespace earshot::safety {
namespace {

// Accept a growth rate only if, with it, the robot is inside every inflating barrier's safe set
// (h1 >= 0 and h2 >= 0 including the time term), the filter stays feasible at full size, and
// the margin at the end of the tick does not reach the robot's position. The probe is left in
// `scratch`; the end-of-tick check needs only h1 (the barriers' geometry, no rows, no QP).
[[nodiscard]] bool growthIsSafe(const World& world, FilterInputs probe, float risk, float rate, float dtS,
                                const SafetyFilter& filter, FilterOutputs& scratch) {
    probe.risk = risk;
    probe.riskRate = rate;
    // Clean: status Ok, no relaxation, every obstacle with h1 >= 0 and h2 >= 0. A probe that is
    // not stops there (no relaxation chain for a candidate that is rejected anyway).
    if (!filter.probe(world, probe, scratch)) {
        return false;
    }
    const float endRisk = math::clampFinite(risk + rate * dtS, 0.0f, 1.0f);
    const FilterParams& params = filter.params();
    const Vec2f position = probe.state.position();
    const float elongation = params.mode == BarrierMode::Elliptical && params.aspect > 1.0f ? params.aspect : 1.0f;
    for (int i = 0; i < world.obstacles.size(); ++i) {
        const Obstacle& o = world.obstacles[i];
        const float inflation = o.dBaseM * endRisk * 1.0f + params.holdMarginM;
        // Outside the disc of the larger semi-axis (at most elongation r + inflation) h1 > 0:
        // only a barrier that may hold the robot needs its shape (with 1 % slack for rounding).
        const float reach = elongation * o.radiusM + inflation;
        if (reach > 0.0f && (position - o.center).squaredNorm() > 1.02f * reach * reach) {
            continue;
        }
        const ObstacleBarrier shape = filter.obstacleShape(i, o, inflation, probe.goal);
        if (cbf::geometryOf(shape.barrier, position).h1 < 0.0f) {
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
    // One probe per tick (one filter evaluation, which the caller can keep as its step):
    // the full step, or a halved one after rejections; a rejection holds this tick.
    float step = desiredStep;
    for (int k = 0; k < halvings_; ++k) {
        step *= 0.5f;
    }
    if (growthIsSafe(world, inputs, risk_, step / dt, dt, filter, scratch)) {
        command.riskRate = step / dt;
        command.held = halvings_ > 0;
        command.evaluated = true;
        halvings_ = 0;
        risk_ += step;
        if (risk_ > 1.0f) risk_ = 1.0f;
        return command;
    }
    halvings_ = halvings_ < 3 ? halvings_ + 1 : 0;  // after an eighth, start again from the full step
    command.riskRate = 0.0f;
    command.held = true;
    return command;
}

}  // namespace earshot::safety
