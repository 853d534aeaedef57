// SPDX-License-Identifier: MIT
#include "earshot/app/state_estimator.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/safety/braking.hpp"

namespace earshot::app {

void StateEstimator::noteCommand(const hal::ActuatorCommand& command, std::uint64_t timeUs) {
    if (!config_.enabled) {
        return;  // nothing predicts: the tick stays as short as without the estimate
    }
    SentCommand& c = history_[next_];
    c.timeUs = timeUs;
    c.accel = command.accelMps2;
    c.velocity = command.velocityMps;
    c.omega = command.omegaRadps;
    next_ = (next_ + 1) % kCommandHistory;
    if (count_ < kCommandHistory) {
        ++count_;
    }
}

void StateEstimator::integrate(UnicycleState& s, float& omega, const SentCommand& c, float durationS) const {
    const float h = durationS / static_cast<float>(kSubsteps);
    const bool velocityDrive = config_.drive == safety::DriveResponse::Velocity;
    // Velocity drive: speed and yaw rate approach the command with time constant lagS, exactly:
    // y(t) = y_cmd + (y0 - y_cmd) e^(-t/lag), whose integral over h is y_cmd h + (y0 - y_cmd) lag
    // (1 - e^(-h/lag)). A zero lag takes the command at once. The distance and the turn of each
    // sub-step are exact; the path bends at the sub-step's mean heading.
    const bool lagging = velocityDrive && config_.lagS > 0.0f;
    const float follow = lagging ? 1.0f - math::expNeg(h / config_.lagS) : 1.0f;
    if (!lagging) {
        omega = c.omega;  // the drive takes the yaw rate at once: no ramp from the previous one
    }
    for (int k = 0; k < kSubsteps; ++k) {
        float distance = 0.0f;
        float turn = 0.0f;
        if (lagging) {
            distance = c.velocity * h + (s.v - c.velocity) * config_.lagS * follow;
            turn = c.omega * h + (omega - c.omega) * config_.lagS * follow;
            s.v += follow * (c.velocity - s.v);
            omega += follow * (c.omega - omega);
        } else if (velocityDrive) {
            distance = c.velocity * h;
            turn = c.omega * h;
            s.v = c.velocity;
        } else {
            distance = s.v * h + 0.5f * c.accel * h * h;
            turn = c.omega * h;
            s.v += c.accel * h;
        }
        const math::SinCos sc = math::sinCos(s.theta + 0.5f * turn);
        s.x += distance * sc.cos;
        s.y += distance * sc.sin;
        s.theta = math::wrapAngle(s.theta + turn);
    }
}

UnicycleState StateEstimator::predict(const UnicycleState& from, float& omega, std::uint64_t fromUs,
                                      std::uint64_t toUs) const {
    UnicycleState s = from;
    if (toUs <= fromUs || count_ == 0) {
        return s;
    }
    // Walk the history oldest first; a command holds from its time to the next one's. Time
    // before the oldest recorded command is predicted with the oldest.
    const int oldest = (next_ - count_ + kCommandHistory) % kCommandHistory;
    std::uint64_t t = fromUs;
    for (int i = 0; i < count_ && t < toUs; ++i) {
        const SentCommand& c = history_[(oldest + i) % kCommandHistory];
        const bool last = i + 1 == count_;
        const std::uint64_t end = last ? toUs : history_[(oldest + i + 1) % kCommandHistory].timeUs;
        if (end <= t) {
            continue;
        }
        const std::uint64_t stop = end < toUs ? end : toUs;
        integrate(s, omega, c, static_cast<float>(stop - t) * 1e-6f);
        t = stop;
    }
    return s;
}

void StateEstimator::restartSetpoint(float commandMps) {
    setpoint_ = commandMps;
    haveSetpoint_ = true;
}

float StateEstimator::speedCommand(float vMps, float accelMps2, float dtS, float aMax) {
    if (!integratesSpeed()) {
        return vMps + accelMps2 * dtS;
    }
    // No usable plan: brake (toward zero, never beyond it).
    const float a = math::isFinite(accelMps2) ? accelMps2 : safety::brakingCommand(vMps, dtS, aMax).x();
    const float direct = vMps + a * dtS;
    const float window = config_.setpointWindowMps > 0.0f ? config_.setpointWindowMps : 0.0f;
    // The set-point is where the drive should be now; kept within the window of the estimate,
    // a stalled or slipping robot does not wind it up. A zero window restarts it at the estimate.
    const float base = math::clampFinite(haveSetpoint_ ? setpoint_ : vMps, vMps - window, vMps + window);
    float next = base + a * dtS;
    // Never across zero where the plain command does not go: no reversing from a lag.
    if (direct >= 0.0f && next < 0.0f) next = 0.0f;
    if (direct <= 0.0f && next > 0.0f) next = 0.0f;
    setpoint_ = next;
    haveSetpoint_ = true;
    // y(dt) = u + (base - u) e^(-dt/lag) = next for the command u below. Braking hard at low
    // speed the lead would ask for reverse; the command stays on the plain command's side of
    // zero, so the drive then stops more slowly than planned (the margin's lag term covers it).
    const float follow = config_.lagS > 0.0f && dtS > 0.0f ? 1.0f - math::expNeg(dtS / config_.lagS) : 1.0f;
    float command = follow > 0.0f ? base + (next - base) / follow : next;
    if (direct >= 0.0f && command < 0.0f) command = 0.0f;
    if (direct <= 0.0f && command > 0.0f) command = 0.0f;
    return command;
}

UnicycleState StateEstimator::update(const hal::OdomSample& sample, std::uint64_t nowUs) {
    if (!config_.enabled) {
        return sample.state;
    }
    float measuredOmega = haveEstimate_ ? estimateOmega_ : 0.0f;
    const std::uint64_t sampleUs = sample.timestampUs < nowUs ? sample.timestampUs : nowUs;
    const UnicycleState measured = predict(sample.state, measuredOmega, sampleUs, nowUs);
    if (!haveEstimate_) {
        estimate_ = measured;
        estimateOmega_ = measuredOmega;
    } else {
        float omega = estimateOmega_;
        const UnicycleState prior = predict(estimate_, omega, estimateUs_, nowUs);
        estimate_.x = prior.x + config_.positionGain * (measured.x - prior.x);
        estimate_.y = prior.y + config_.positionGain * (measured.y - prior.y);
        estimate_.v = prior.v + config_.speedGain * (measured.v - prior.v);
        estimate_.theta =
            math::wrapAngle(prior.theta + config_.headingGain * math::wrapAngle(measured.theta - prior.theta));
        estimateOmega_ = omega;
    }
    estimateUs_ = nowUs;
    haveEstimate_ = true;
    return estimate_;
}

}  // namespace earshot::app
