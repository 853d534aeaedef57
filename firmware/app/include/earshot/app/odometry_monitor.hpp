// SPDX-License-Identifier: MIT
#pragma once
// The first stage of a tick: decides whether this tick's odometry sample may be used. A sample
// is rejected when the read failed, the source flagged it, it is not finite, too old, repeated
// for too many ticks, or moved further than the dynamics allow since the previous one; after a
// rejection the fault is held until enough consecutive good samples arrive. Bounded, no heap.
#include <cstdint>

#include "hal/odometry_source.hpp"
#include "hal/status.hpp"

namespace earshot::app {

struct OdometryLimits {
    std::uint32_t maxAgeUs = 200000;  ///< older odometry is stale: brake
    /// Plausibility: a sample is rejected when it moved further than the dynamics allow since
    /// the previous one (dt from the timestamps): |dp| > |v| dt + aMax dt^2 / 2 + posMarginM,
    /// |dv| > aMax dt + velMarginMps, |dtheta| > omegaMax dt + headingMarginRad.
    float posMarginM = 0.05f;
    float velMarginMps = 0.1f;
    float headingMarginRad = 0.05f;
    int staleTicks = 3;    ///< same sample timestamp for this many ticks: stale
    int recoverTicks = 3;  ///< consecutive good samples needed to leave an odometry fault
};

/// Counted odometry faults (saturating); each tick brakes.
struct OdometryFaults {
    std::uint32_t notReady = 0;     ///< no sample: brake
    std::uint32_t invalid = 0;      ///< sample flagged invalid or non-finite
    std::uint32_t stale = 0;        ///< sample older than maxAgeUs, or repeated
    std::uint32_t error = 0;        ///< read failed
    std::uint32_t implausible = 0;  ///< jump beyond the dynamics
    std::uint32_t holdTicks = 0;    ///< good samples braked through while the fault is held
};

struct OdometryVerdict {
    bool good = false;    ///< this sample passed every check
    bool usable = false;  ///< good, and no fault is being held: the loop may filter with it
};

class OdometryMonitor {
public:
    /// aMax [m/s^2] and omegaMax [rad/s] bound the plausible motion between two samples.
    OdometryMonitor(const OdometryLimits& limits, float aMax, float omegaMax)
        : limits_(limits), aMax_(aMax), omegaMax_(omegaMax) {}

    /// Classifies this tick's read (`status`, `sample`) at time nowUs; counts the fault kinds.
    OdometryVerdict check(hal::Status status, const hal::OdomSample& sample, std::uint64_t nowUs);

    /// The speed to brake on this tick: the sample's if it is good (a fault is held), else the
    /// estimate, which follows the braking commands so a lost sensor never means reversing.
    [[nodiscard]] float brakingSpeed(const hal::OdomSample& sample, const OdometryVerdict& verdict) const {
        return verdict.good ? sample.state.v : speedEstimateMps_;
    }
    /// After braking from speedMps with acceleration accelMps2 for dtS: the speed estimate.
    void followBraking(float speedMps, float accelMps2, float dtS);

    /// True while odometry is faulted (braking) or the fault is being held.
    [[nodiscard]] bool faulted() const { return faulted_; }
    [[nodiscard]] const OdometryFaults& faults() const { return faults_; }

private:
    bool checkSample(hal::Status status, const hal::OdomSample& sample, std::uint64_t nowUs);

    OdometryLimits limits_;
    float aMax_;
    float omegaMax_;
    OdometryFaults faults_{};
    float speedEstimateMps_ = 0.0f;
    hal::OdomSample prev_{};  ///< previous finite sample (plausibility reference)
    bool havePrev_ = false;
    int sameStampTicks_ = 0;  ///< consecutive ticks without a new sample timestamp
    bool faulted_ = false;
    int goodRun_ = 0;  ///< consecutive good samples since the last fault
};

}  // namespace earshot::app
