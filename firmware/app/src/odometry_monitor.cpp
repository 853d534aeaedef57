// SPDX-License-Identifier: MIT
#include "earshot/app/odometry_monitor.hpp"

#include <cmath>

#include "earshot/app/elapsed.hpp"
#include "earshot/app/port_status.hpp"
#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::app {

bool OdometryMonitor::checkSample(hal::Status status, const hal::OdomSample& odom, std::uint64_t nowUs) {
    if (!readReturnedData(status, faults_)) {
        return false;
    }
    if (!odom.valid || !math::isFinite(odom.state)) {
        math::saturatingAdd(faults_.invalid);
        return false;
    }
    // Stale: too old, or the same sample again for staleTicks ticks (the source stopped).
    const bool repeated = havePrev_ && odom.timestampUs == prev_.timestampUs;
    sameStampTicks_ = repeated ? (sameStampTicks_ < 0x7fff ? sameStampTicks_ + 1 : sameStampTicks_) : 0;
    const int staleTicks = limits_.staleTicks < 1 ? 1 : limits_.staleTicks;
    if (elapsedUs(odom.timestampUs, nowUs) > limits_.maxAgeUs || sameStampTicks_ >= staleTicks) {
        math::saturatingAdd(faults_.stale);
        return false;
    }
    if (havePrev_ && !repeated) {
        // Plausibility against the previous finite sample: no jump beyond the dynamics.
        const hal::OdomSample& p = prev_;
        bool plausible = odom.timestampUs > p.timestampUs;
        if (plausible) {
            const float dtS = static_cast<float>(odom.timestampUs - p.timestampUs) * 1.0e-6f;
            const float dx = odom.state.x - p.state.x;
            const float dy = odom.state.y - p.state.y;
            const float reach = std::fabs(p.state.v) * dtS + 0.5f * aMax_ * dtS * dtS + limits_.posMarginM;
            const float dv = std::fabs(odom.state.v - p.state.v);
            const float dTheta = std::fabs(math::wrapAngle(odom.state.theta - p.state.theta));
            plausible = dx * dx + dy * dy <= reach * reach && dv <= aMax_ * dtS + limits_.velMarginMps &&
                        dTheta <= omegaMax_ * dtS + limits_.headingMarginRad;
        }
        // Re-anchor on the new sample either way: a consistent new track is accepted after
        // recoverTicks good samples; a single spike costs two rejected ticks.
        prev_ = odom;
        if (!plausible) {
            math::saturatingAdd(faults_.implausible);
            return false;
        }
        return true;
    }
    prev_ = odom;
    havePrev_ = true;
    return true;
}

OdometryVerdict OdometryMonitor::check(hal::Status status, const hal::OdomSample& sample, std::uint64_t nowUs) {
    OdometryVerdict verdict;
    verdict.good = checkSample(status, sample, nowUs);
    // A fault is held until recoverTicks consecutive good samples (the last one is used).
    if (!verdict.good) {
        faulted_ = true;
        goodRun_ = 0;
    } else if (faulted_) {
        ++goodRun_;
        if (goodRun_ >= (limits_.recoverTicks < 1 ? 1 : limits_.recoverTicks)) {
            faulted_ = false;
            goodRun_ = 0;
        } else {
            math::saturatingAdd(faults_.holdTicks);
        }
    }
    verdict.usable = verdict.good && !faulted_;
    if (verdict.usable) {
        speedEstimateMps_ = sample.state.v;
    }
    return verdict;
}

void OdometryMonitor::followBraking(float speedMps, float accelMps2, float dtS) {
    speedEstimateMps_ = math::isFinite(speedMps) ? speedMps + accelMps2 * dtS : 0.0f;
}

}  // namespace earshot::app
