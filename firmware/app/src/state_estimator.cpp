// SPDX-License-Identifier: MIT
#include "earshot/app/state_estimator.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::app {

void StateEstimator::noteCommand(const hal::ActuatorCommand& command, std::uint64_t timeUs) {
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
    // Velocity drive: speed and yaw rate approach the command with time constant lagS (exactly
    // discretised); a zero lag follows it at once.
    const float follow = velocityDrive && config_.lagS > 0.0f ? 1.0f - std::exp(-h / config_.lagS) : 1.0f;
    for (int k = 0; k < kSubsteps; ++k) {
        float v1 = 0.0f;
        float w1 = 0.0f;
        if (velocityDrive) {
            v1 = s.v + follow * (c.velocity - s.v);
            w1 = omega + follow * (c.omega - omega);
        } else {
            v1 = s.v + c.accel * h;
            w1 = c.omega;
        }
        // Midpoint rule on the heading and speed of the sub-step.
        const float vMid = 0.5f * (s.v + v1);
        const float thetaMid = s.theta + 0.5f * h * (omega + w1) * 0.5f;
        const math::SinCos sc = math::sinCos(thetaMid);
        s.x += vMid * sc.cos * h;
        s.y += vMid * sc.sin * h;
        s.theta = math::wrapAngle(s.theta + 0.5f * (omega + w1) * h);
        s.v = v1;
        omega = w1;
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

float StateEstimator::speedCommand(float vMps, float accelMps2, float dtS, float aMax) {
    if (!integratesSpeed()) {
        return vMps + accelMps2 * dtS;
    }
    const float lead = aMax * config_.setpointLeadS;
    const float base = haveSetpoint_ ? setpoint_ : vMps;
    setpoint_ = math::clampFinite(base + accelMps2 * dtS, vMps - lead, vMps + lead);
    haveSetpoint_ = true;
    return setpoint_;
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
