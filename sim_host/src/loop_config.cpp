// SPDX-License-Identifier: MIT
#include "sim/loop_config.hpp"

#include <algorithm>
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

namespace {

earshot::app::LoopConfig idealLoopConfig(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles,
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

TrialImperfections upperEnds(const ImperfectionSpec& spec) {
    TrialImperfections t;
    t.positionSigmaM = spec.positionSigmaM.hi;
    t.headingSigmaRad = spec.headingSigmaRad.hi;
    t.speedSigmaMps = spec.speedSigmaMps.hi;
    t.latencyS = spec.latencyS.hi;
    t.lagS = spec.lagS.hi;
    t.deadbandMps = spec.deadbandMps;
    t.deadbandRadps = spec.deadbandRadps;
    return t;
}

/// The narrowest planning clearance a robot grown by its robust margin tries (docs/plant.md).
constexpr float kGrownFallbackClearanceM = 0.01f;

}  // namespace

bool robustApplies(const Scenario& sc, const ControllerSpec& controller) {
    return controller.beyondPaper && controller.mode != earshot::safety::BarrierMode::Nominal && sc.robust.enabled &&
           (sc.plant == PlantModel::Mujoco || sc.imperfections.any());
}

earshot::safety::UncertaintyBounds uncertaintyBounds(const Scenario& sc, const TrialImperfections* trial) {
    const TrialImperfections im = trial != nullptr ? *trial : upperEnds(sc.imperfections);
    const RobustSpec& rb = sc.robust;
    // A fixed-gain estimate x += K (z - x) of white noise has standard deviation sigma sqrt(K / (2 - K)).
    const double k = rb.estimatorGain;
    const double averaged = std::sqrt(k / (2.0 - k));
    earshot::safety::UncertaintyBounds b;
    // 3.5 sigma of a 2-D error of independent axes is exceeded with probability exp(-3.5^2 / 2) ~ 0.2 %.
    b.positionErrorM =
        static_cast<float>(rb.positionErrorM >= 0.0 ? rb.positionErrorM : 3.5 * im.positionSigmaM * averaged);
    b.headingErrorRad =
        static_cast<float>(rb.headingErrorRad >= 0.0 ? rb.headingErrorRad : 3.0 * im.headingSigmaRad * averaged);
    b.speedErrorMps =
        static_cast<float>(rb.speedErrorMps >= 0.0 ? rb.speedErrorMps : 3.0 * im.speedSigmaMps * averaged);
    // The estimate predicts over the sample's age, but its speed and heading errors act over it.
    b.latencyS = static_cast<float>(im.latencyS);
    b.deadbandMps = static_cast<float>(im.deadbandMps);
    b.deadbandRadps = static_cast<float>(im.deadbandRadps);
    b.lagS = static_cast<float>(rb.lagS >= 0.0 ? rb.lagS : im.lagS);
    b.drive = sc.plant == PlantModel::Mujoco ? earshot::safety::DriveResponse::Velocity
                                             : earshot::safety::DriveResponse::Acceleration;
    return b;
}

earshot::safety::RobustMarginTerms robustMarginOf(const Scenario& sc, const ControllerSpec& controller,
                                                  const TrialImperfections* trial) {
    if (!robustApplies(sc, controller) || !sc.robust.margin) {
        return {};
    }
    // The fastest the robot drives: the tracker's v_des, an external planner's clamp, the start.
    double fastest = std::max(sc.controller.vDesMps, std::fabs(sc.startVMps));
    if (sc.nominal.external) fastest = std::max(fastest, sc.nominal.vMaxMps);
    const auto vMax = static_cast<float>(fastest);
    return earshot::safety::robustMargin(uncertaintyBounds(sc, trial), vMax, 0.0f,
                                         static_cast<float>(sc.controller.aMax),
                                         static_cast<float>(sc.controller.omegaMax), controlPeriod(sc).seconds());
}

earshot::app::LoopConfig loopConfig(const Scenario& sc, const std::vector<ObstacleSpec>& obstacles,
                                    const ControllerSpec& controller, const TrialImperfections* trial) {
    earshot::app::LoopConfig config = idealLoopConfig(sc, obstacles, controller);
    if (!sc.imperfections.any() && sc.plant == PlantModel::Unicycle) {
        return config;
    }
    // Late and noisy odometry is not a fault: allow the latency in the age check and the noise
    // in the plausibility check (8 standard deviations of a difference of two samples).
    const double latencyUs = std::ceil(sc.imperfections.latencyS.hi * 1e6);
    config.odometry.maxAgeUs = 2 * config.period.us() + static_cast<std::uint32_t>(latencyUs);
    config.odometry.posMarginM += static_cast<float>(8.0 * std::sqrt(2.0) * sc.imperfections.positionSigmaM.hi);
    config.odometry.velMarginMps += static_cast<float>(8.0 * std::sqrt(2.0) * sc.imperfections.speedSigmaMps.hi);
    config.odometry.headingMarginRad += static_cast<float>(8.0 * std::sqrt(2.0) * sc.imperfections.headingSigmaRad.hi);
    if (!robustApplies(sc, controller)) {
        return config;
    }
    const earshot::safety::UncertaintyBounds bounds = uncertaintyBounds(sc, trial);
    config.estimator.enabled = true;
    config.estimator.drive = bounds.drive;
    config.estimator.lagS = bounds.lagS;
    config.estimator.setpointWindowMps = earshot::safety::setpointWindow(bounds);
    const auto gain = static_cast<float>(sc.robust.estimatorGain);
    config.estimator.positionGain = gain;
    config.estimator.headingGain = gain;
    config.estimator.speedGain = gain;
    const float margin = robustMarginOf(sc, controller, trial).total;
    earshot::app::growRobot(config, margin);
    // The narrowest way the planner tries keeps fallbackClearanceM beyond the full margins: for
    // a grown robot the margin is part of that room, down to a floor.
    config.route.fallbackClearanceM = std::max(kGrownFallbackClearanceM, config.route.fallbackClearanceM - margin);
    if (!(config.route.map.clearanceM > 0.0f)) {
        config.filter.majorCapM = config.route.fallbackClearanceM;  // ellipses still never cover a planned route
    }
    // The zero-order-hold allowance the filter keeps from every obstacle (holdMarginM), kept from
    // the walls too: a physical robot touches a wall at exactly its clearance.
    for (int i = 0; i < config.walls.size(); ++i) {
        config.walls[i].clearanceM += config.filter.holdMarginM;
    }
    return config;
}

}  // namespace sim
