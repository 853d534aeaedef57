// SPDX-License-Identifier: MIT
#include "earshot/app/control_loop.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/safety/obstacle_selection.hpp"

namespace earshot::app {

namespace {

void bump(std::uint32_t& counter) {
    if (counter != 0xffffffffu) {
        ++counter;
    }
}

std::uint32_t elapsedUs(std::uint64_t fromUs, std::uint64_t toUs) {
    if (toUs <= fromUs) {
        return 0u;
    }
    const std::uint64_t d = toUs - fromUs;
    return d > 0xffffffffull ? 0xffffffffu : static_cast<std::uint32_t>(d);
}

}  // namespace

ControlLoop::ControlLoop(const LoopConfig& config, const hal::Clock& clock, const hal::Clock& execClock,
                         hal::OdometrySource& odometry, hal::ActuatorSink& actuator,
                         hal::Telemetry* telemetry)
    : config_(config),
      clock_(clock),
      execClock_(execClock),
      odometry_(odometry),
      actuator_(actuator),
      telemetry_(telemetry),
      filter_(config.filter),
      governor_(config.governor),
      resolver_(config.deadlock) {
    const int waypointCount = config_.waypointCount < 0 ? 0 : config_.waypointCount;
    (void)tracker_.load(config_.waypoints.data(), waypointCount, config_.reachToleranceM);
    inputs_.obstacles = config_.obstacles;
    inputs_.obstacleCount = config_.obstacleCount;
    inputs_.mode = config_.mode;
    inputs_.walls = config_.walls;
    inputs_.wallCount = config_.wallCount;
    config_.worldCount = config_.worldCount < 0 ? 0
                         : config_.worldCount > kMaxWorldObstacles ? kMaxWorldObstacles
                                                                   : config_.worldCount;
}

bool ControlLoop::checkOdometry(hal::Status status, const hal::OdomSample& odom, std::uint64_t nowUs) {
    switch (status) {
        case hal::Status::Ok:
        case hal::Status::Overrun: break;
        case hal::Status::Stale: bump(faults_.odomStale); return false;
        case hal::Status::Invalid: bump(faults_.odomInvalid); return false;
        case hal::Status::NotReady: bump(faults_.odomNotReady); return false;
        case hal::Status::Error: bump(faults_.odomError); return false;
    }
    if (!odom.valid || !math::isFinite(odom.state)) {
        bump(faults_.odomInvalid);
        return false;
    }
    // Stale: too old, or the same sample again for odomStaleTicks ticks (the source stopped).
    const bool repeated = havePrevOdom_ && odom.timestampUs == prevOdom_.timestampUs;
    sameStampTicks_ = repeated ? (sameStampTicks_ < 0x7fff ? sameStampTicks_ + 1 : sameStampTicks_) : 0;
    const int staleTicks = config_.odomStaleTicks < 1 ? 1 : config_.odomStaleTicks;
    if (elapsedUs(odom.timestampUs, nowUs) > config_.odomMaxAgeUs || sameStampTicks_ >= staleTicks) {
        bump(faults_.odomStale);
        return false;
    }
    if (havePrevOdom_ && !repeated) {
        // Plausibility against the previous finite sample: no jump beyond the dynamics.
        const hal::OdomSample& p = prevOdom_;
        bool plausible = odom.timestampUs > p.timestampUs;
        if (plausible) {
            const float dtS = static_cast<float>(odom.timestampUs - p.timestampUs) * 1.0e-6f;
            const float aMax = config_.filter.nominal.aMax;
            const float omegaMax = config_.filter.nominal.omegaMax;
            const float dx = odom.state.x - p.state.x;
            const float dy = odom.state.y - p.state.y;
            const float reach = std::fabs(p.state.v) * dtS + 0.5f * aMax * dtS * dtS + config_.odomPosMarginM;
            const float dv = std::fabs(odom.state.v - p.state.v);
            const float dTheta = std::fabs(math::wrapAngle(odom.state.theta - p.state.theta));
            plausible = dx * dx + dy * dy <= reach * reach && dv <= aMax * dtS + config_.odomVelMarginMps &&
                        dTheta <= omegaMax * dtS + config_.odomHeadingMarginRad;
        }
        // Re-anchor on the new sample either way: a consistent new track is accepted after
        // odomRecoverTicks good samples; a single spike costs two rejected ticks.
        prevOdom_ = odom;
        if (!plausible) {
            bump(faults_.odomImplausible);
            return false;
        }
        return true;
    }
    prevOdom_ = odom;
    havePrevOdom_ = true;
    return true;
}

void ControlLoop::brake(float speedMps) {
    const float dtS = config_.filter.dtS > 0.0f ? config_.filter.dtS : 0.1f;
    const float aMax = config_.filter.nominal.aMax;
    const float v = math::isFinite(speedMps) ? speedMps : 0.0f;
    // Reset in place: a FilterOutputs temporary is 1.3 KB of stack on the MCU.
    outputs_.status = safety::FilterStatus::Ok;
    outputs_.qpStatus = qp::Status::Optimal;
    outputs_.barrierCount = 0;
    outputs_.wallCount = 0;
    outputs_.relaxation = safety::Relaxation::None;
    outputs_.inflationScale = 1.0f;
    outputs_.recovering = false;
    outputs_.u = Vec2f(math::clampFinite(-v / dtS, -aMax, aMax), 0.0f);
    outputs_.uNom = outputs_.u;
    outputs_.vCommandMps = 0.0f;
    outputs_.dtS = dtS;
}

TickOutcome ControlLoop::tick(float risk, bool audioFault) {
    const std::uint64_t startUs = clock_.nowUs();
    const std::uint64_t execStartUs = execClock_.nowUs();
    if (ticks_ > 0) {
        const std::uint32_t intervalUs = elapsedUs(lastStartUs_, startUs);
        stats_.period.add(intervalUs);
        if (static_cast<std::uint64_t>(intervalUs) * 2u > static_cast<std::uint64_t>(config_.periodUs) * 3u) {
            bump(stats_.slips);
        }
    }
    lastStartUs_ = startUs;

    // Audio path faulted (stalled, or the detector's fail-safe on): assume the hazard.
    if (audioFault) {
        bump(faults_.audioFault);
        risk = 1.0f;
    }
    // Risk: anything outside [0, 1] is a fault; assume the hazard is present (full margin).
    if (!(risk >= 0.0f && risk <= 1.0f)) {
        bump(faults_.riskInvalid);
        risk = 1.0f;
    }
    risk_ = risk;

    hal::OdomSample odom{};
    const hal::Status odomStatus = odometry_.read(odom);
    const bool good = checkOdometry(odomStatus, odom, startUs);
    // A fault is held until odomRecoverTicks consecutive good samples (the last one is used).
    if (!good) {
        odomFaulted_ = true;
        goodRun_ = 0;
    } else if (odomFaulted_) {
        ++goodRun_;
        if (goodRun_ >= (config_.odomRecoverTicks < 1 ? 1 : config_.odomRecoverTicks)) {
            odomFaulted_ = false;
            goodRun_ = 0;
        } else {
            bump(faults_.odomHoldTicks);
        }
    }
    const bool usable = good && !odomFaulted_;

    TickOutcome outcome = TickOutcome::Filtered;
    if (!usable) {
        // Brake on the best speed known: this sample's if it is good (fault held), else the
        // estimate, which follows the braking commands so a lost sensor never means reversing.
        const float v = good ? odom.state.v : lastGoodSpeedMps_;
        brake(v);
        const float dtS = config_.filter.dtS > 0.0f ? config_.filter.dtS : 0.1f;
        lastGoodSpeedMps_ = math::isFinite(v) ? v + outputs_.u.x() * dtS : 0.0f;
        outcome = TickOutcome::Braked;
    } else {
        lastGoodSpeedMps_ = odom.state.v;
        const bool done = tracker_.update(odom.state.position());
        if (done) {
            brake(odom.state.v);
            outcome = TickOutcome::GoalReached;
        } else {
            inputs_.state = odom.state;
            inputs_.goal = tracker_.current();
            if (config_.worldCount > 0) {
                // More obstacles than the filter holds: the most critical at the full target
                // margin are kept, the others counted.
                dropped_ = safety::selectMostCritical(config_.world.data(), config_.worldCount, odom.state, risk,
                                                      inputs_);
                if (dropped_ > 0) {
                    bump(faults_.obstaclesDropped);
                }
            }
            if (config_.resolveDeadlocks) {
                // Uses last tick's barrier reports; only the nominal command's target changes.
                inputs_.steerTarget = resolver_.update(inputs_, outputs_, config_.reachToleranceM);
                inputs_.steerOverride = resolver_.escaping();
            }
            if (config_.governInflation) {
                const safety::RiskCommand governed = governor_.update(risk, inputs_, filter_, outputs_);
                inputs_.risk = governed.risk;
                // Growth enters the constraint as a time term; shrinking does not: the margin
                // is held static for the tick (it only gets smaller, so that is conservative).
                // Letting the robot close in at the shrink rate fails when the ramp stops.
                inputs_.riskRate = governed.riskRate > 0.0f ? governed.riskRate : 0.0f;
            } else {
                inputs_.risk = risk;
                inputs_.riskRate = 0.0f;
            }
            filter_.step(inputs_, outputs_);
            if (outputs_.status == safety::FilterStatus::InvalidInput) {
                bump(faults_.filterInvalid);
            } else if (outputs_.status == safety::FilterStatus::Infeasible) {
                bump(faults_.filterInfeasible);
            }
        }
    }

    command_.accelMps2 = outputs_.u.x();
    command_.omegaRadps = outputs_.u.y();
    command_.velocityMps = outputs_.vCommandMps;
    command_.timestampUs = startUs;
    if (actuator_.write(command_) != hal::Status::Ok) {
        bump(faults_.actuatorError);
    }

    if (telemetry_ != nullptr) {
        hal::TelemetryRecord record{};
        record.timeUs = startUs;
        record.tick = ticks_;
        record.state = odom.state;
        record.risk = risk;
        record.waypointIndex = tracker_.index();
        record.filter = &outputs_;
        if (telemetry_->publish(record) != hal::Status::Ok) {
            bump(faults_.telemetryDropped);
        }
    }

    const std::uint32_t execUs = elapsedUs(execStartUs, execClock_.nowUs());
    stats_.execution.add(execUs);
    if (execUs > config_.periodUs) {
        bump(stats_.overruns);
    }
    bump(ticks_);
    return outcome;
}

}  // namespace earshot::app
