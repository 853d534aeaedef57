// SPDX-License-Identifier: MIT
#include "earshot/app/control_loop.hpp"

#include "earshot/app/elapsed.hpp"
#include "earshot/app/tick_output.hpp"
#include "earshot/math/saturate.hpp"
#include "earshot/safety/braking.hpp"

namespace earshot::app {

ControlLoop::ControlLoop(const LoopConfig& config, const hal::Clock& clock, const hal::Clock& execClock,
                         hal::OdometrySource& odometry, hal::ActuatorSink& actuator, hal::Telemetry* telemetry,
                         hal::CommandSource* command)
    : config_(config),
      dtS_(config.period.seconds()),
      clock_(clock),
      execClock_(execClock),
      odometrySource_(odometry),
      actuator_(actuator),
      telemetry_(telemetry),
      commandSource_(command),
      odometry_(config.odometry, config.filter.nominal.aMax, config.filter.nominal.omegaMax),
      external_(config.external, config.filter.nominal.aMax, config.filter.nominal.omegaMax, dtS_),
      route_(config_.planRoutes, config_.route, config_.period, config_.obstacles.data(), config_.obstacles.size(),
             config_.walls.data(), config_.walls.size()),
      filterStage_(config_),
      estimator_(config_.estimator) {
    (void)tracker_.load(config_.waypoints.data(), config_.waypoints.size(), config_.reachToleranceM);
    if (!config_.waypoints.empty()) {
        alignGoal_ = config_.waypoints[config_.waypoints.size() - 1];
    }
}

LoopFaults ControlLoop::faults() const {
    LoopFaults f;
    f.odometry = odometry_.faults();
    f.command = external_.faults();
    f.risk = riskFaults_;
    f.route = route_.faults();
    f.filter = filterStage_.faults();
    f.actuatorError = actuatorErrors_;
    f.telemetryDropped = telemetryDropped_;
    return f;
}

inline void ControlLoop::noteTickStart(std::uint64_t startUs) {
    if (ticks_ > 0) {
        const std::uint32_t intervalUs = elapsedUs(lastStartUs_, startUs);
        stats_.period.add(intervalUs);
        if (static_cast<std::uint64_t>(intervalUs) * 2u > static_cast<std::uint64_t>(config_.period.us()) * 3u) {
            math::saturatingAdd(stats_.slips);
        }
    }
    lastStartUs_ = startUs;
}

inline void ControlLoop::brake(float speedMps) {
    safety::resetOutputs(outputs_, dtS_);
    outputs_.u = safety::brakingCommand(speedMps, dtS_, config_.filter.nominal.aMax);
    outputs_.uNom = outputs_.u;
}

inline void ControlLoop::actuateAndPublish(std::uint64_t startUs, const hal::OdomSample& odom, float speedMps,
                                           bool braked) {
    command_ = actuatorCommand(outputs_, startUs);
    if (estimator_.integratesSpeed()) {
        if (braked || outputs_.status == safety::FilterStatus::InvalidInput) {
            estimator_.restartSetpoint(command_.velocityMps);
        } else {
            command_.velocityMps = estimator_.speedCommand(speedMps, outputs_.u.x(), dtS_, config_.filter.nominal.aMax);
        }
    }
    if (actuator_.write(command_) != hal::Status::Ok) {
        math::saturatingAdd(actuatorErrors_);
    }
    estimator_.noteCommand(command_, startUs);
    if (telemetry_ != nullptr) {
        hal::TelemetryRecord record;
        record.timeUs = startUs;
        record.tick = ticks_;
        record.state = odom.state;
        record.risk = risk_;
        record.waypointIndex = tracker_.index();
        record.routeStatus = static_cast<std::uint8_t>(route_.status());
        describeOutputs(outputs_, record);
        if (telemetry_->publish(record) != hal::Status::Ok) {
            math::saturatingAdd(telemetryDropped_);
        }
    }
}

TickOutcome ControlLoop::tick(const RiskSample& risk) {
    const std::uint64_t startUs = clock_.nowUs();
    const std::uint64_t execStartUs = execClock_.nowUs();
    noteTickStart(startUs);

    // 1. Odometry: may this tick's sample be used?
    hal::OdomSample odom{};
    const hal::Status odomStatus = odometrySource_.read(odom);
    const OdometryVerdict verdict = odometry_.check(odomStatus, odom, startUs);

    // The state the filter works on: the sample as it is, or the latency-compensated estimate.
    UnicycleState state = odom.state;
    if (verdict.usable) {
        state = estimator_.update(odom, startUs);
    } else {
        estimator_.reset();
    }

    // 2. Risk: a faulted audio path or an invalid z means the hazard is assumed present.
    risk_ = enforceableRisk(risk, riskFaults_);

    // 3. Tracker, 4. route target, 5. filter and route planning, or the braking command.
    TickOutcome outcome = TickOutcome::Filtered;
    if (!verdict.usable) {
        const float v = odometry_.brakingSpeed(odom, verdict);
        state.v = v;
        brake(v);
        odometry_.followBraking(v, outputs_.u.x(), dtS_);
        outcome = TickOutcome::Braked;
    } else if (config_.nominal == NominalSource::External) {
        // 3. The external command instead of the tracker and the route stage; the filter
        // guards it, or the braking command when it is missing or unusable.
        hal::VelocityCommand command{};
        const hal::Status commandStatus =
            commandSource_ != nullptr ? commandSource_->read(command) : hal::Status::NotReady;
        const ExternalNominalCommand nominal = external_.update(commandStatus, command, state.v, startUs);
        filterStage_.runExternal(state, alignGoal_, nominal.uNom, risk_, outputs_);
        outcome = nominal.usable ? TickOutcome::Filtered : TickOutcome::CommandLost;
    } else if (tracker_.update(state.position())) {
        brake(state.v);
        outcome = route_.skipped() > 0 ? TickOutcome::Unreachable : TickOutcome::GoalReached;
    } else {
        const RouteTarget target = route_.update(state, tracker_, filterStage_.resolver().escaping());
        int filterWork = 0;
        if (target.unreachable) {
            brake(state.v);
            outcome = TickOutcome::Unreachable;
        } else {
            filterStage_.run(state, tracker_.current(), target.point, target.stop, target.hold, risk_, outputs_);
            filterWork = filterStage_.lastWork();
        }
        // Route planning in what the filter left of the tick (its result serves the next ticks).
        route_.work(tracker_, config_.route.tickWork - filterWork);
    }

    // 6. Actuator and telemetry.
    const bool braked =
        outcome == TickOutcome::Braked || outcome == TickOutcome::GoalReached || outcome == TickOutcome::Unreachable;
    actuateAndPublish(startUs, odom, state.v, braked);

    const std::uint32_t execUs = elapsedUs(execStartUs, execClock_.nowUs());
    stats_.execution.add(execUs);
    if (execUs > config_.period.us()) {
        math::saturatingAdd(stats_.overruns);
    }
    math::saturatingAdd(ticks_);
    return outcome;
}

}  // namespace earshot::app
