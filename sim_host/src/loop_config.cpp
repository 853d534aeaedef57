// SPDX-License-Identifier: MIT
#include "sim/loop_config.hpp"

#include <cmath>

namespace sim {

using earshot::Vec2f;

namespace {

Vec2f toVec(const Point& p) { return Vec2f(static_cast<float>(p.x), static_cast<float>(p.y)); }

}  // namespace

earshot::ControlPeriod controlPeriod(const Scenario& scenario) {
    return earshot::ControlPeriod(static_cast<std::uint32_t>(std::llround(scenario.controller.dtS * 1e6)));
}

earshot::safety::FilterParams filterParams(const Scenario& scenario, earshot::safety::BarrierMode mode) {
    const ControllerParams& c = scenario.controller;
    earshot::safety::FilterParams p;
    p.mode = mode;
    p.c1 = static_cast<float>(c.c1);
    p.c2 = static_cast<float>(c.c2);
    p.aspect = static_cast<float>(c.aspect);
    p.qpWeight = Vec2f(static_cast<float>(c.qpWeightA), static_cast<float>(c.qpWeightOmega));
    p.nominal.k1 = static_cast<float>(c.k1);
    p.nominal.k2 = static_cast<float>(c.k2);
    p.nominal.vDesMps = static_cast<float>(c.vDesMps);
    p.nominal.aMax = static_cast<float>(c.aMax);
    p.nominal.omegaMax = static_cast<float>(c.omegaMax);
    return p;
}

earshot::app::LoopConfig loopConfig(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles,
                                    const ControllerSpec& controller) {
    namespace safety = earshot::safety;
    earshot::app::LoopConfig config;
    config.period = controlPeriod(sc);
    config.filter = filterParams(sc, controller.mode);
    for (const ObstacleSpec& o : obstacles) {
        (void)config.obstacles.push(
            safety::Obstacle{toVec(o.center), static_cast<float>(o.radiusM), static_cast<float>(o.dBaseM)});
    }
    for (const Point& w : sc.waypoints) {
        (void)config.waypoints.push(toVec(w));
    }
    config.reachToleranceM = static_cast<float>(sc.reachToleranceM);
    config.odometry.maxAgeUs = 2 * config.period.us();
    if (controller.beyondPaper && controller.mode != safety::BarrierMode::Nominal) {
        config.filter.relax = true;
        config.filter.goalClearanceM = static_cast<float>(sc.reachToleranceM);
        config.filter.holdMarginM = 0.003f;  // zero-order-hold drift allowance (docs/safety.md)
        config.governInflation = true;
        config.governor.maxRiskRatePerS = static_cast<float>(sc.controller.inflationRatePerS);
        config.resolveDeadlocks = true;
        config.filter.nominal.law = earshot::control::NominalLaw::Scheduled;
        config.planRoutes = true;
        config.route.map.clearanceM = static_cast<float>(sc.routeClearanceM);
        // Ellipses never reach past the planning clearance, so they never cover a planned route.
        config.filter.majorCapM =
            config.route.map.clearanceM > 0.0f ? config.route.map.clearanceM : config.route.fallbackClearanceM;
        config.route.onUnreachable = sc.onUnreachable == UnreachablePolicy::Skip ? earshot::app::OnUnreachable::Skip
                                                                                 : earshot::app::OnUnreachable::Stop;
        for (const Wall& w : sc.walls) {
            (void)config.walls.push(
                safety::Wall{toVec(w.from), toVec(w.to), static_cast<float>(sc.controller.wallClearanceM)});
        }
    }
    if (sc.nominal.external) {
        // The planner outside owns where the robot goes: no tracker, routes or escapes.
        config.nominal = earshot::app::NominalSource::External;
        config.external.maxAgeUs = static_cast<std::uint32_t>(std::llround(sc.nominal.commandTimeoutS * 1e6));
        config.external.vMaxMps = static_cast<float>(sc.nominal.vMaxMps);
        config.external.speedTimeConstantS = static_cast<float>(sc.nominal.speedTimeConstantS);
        config.planRoutes = false;
        config.resolveDeadlocks = false;
    }
    return config;
}

}  // namespace sim
