// SPDX-License-Identifier: MIT
#pragma once
// Imperfect odometry for the simulator: wraps the true plant state (recorded at every plant
// sub-step) into an OdometrySource that is late, noisy and sometimes silent. Deterministic for a
// given seed: its own SplitMix64 streams and a polar Gaussian, no <random> distributions (their
// output is implementation-defined).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

#include "hal/clock.hpp"
#include "hal/odometry_source.hpp"
#include "hal/status.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace hal::host {

struct OdometryImperfections {
    double positionSigmaM = 0;      ///< Gaussian noise on x and on y (independent), per Ok read [m]
    double headingSigmaRad = 0;     ///< Gaussian noise on theta, per Ok read [rad]
    double speedSigmaMps = 0;       ///< Gaussian noise on v, per Ok read [m/s]
    double latencyS = 0;            ///< a read returns the truth measured this long ago, [0, 1] s
    double dropoutProbability = 0;  ///< chance that a read outside a drop-out starts one, [0, 1)
    double dropoutMeanS = 0.05;     ///< mean of the exponentially distributed drop-out length [s]
    std::uint64_t seed = 1;         ///< seeds both the noise and the drop-out streams
};

/// 64-bit: no run can wrap them.
struct ImperfectOdometryCounters {
    std::uint64_t reads = 0;            ///< read() calls
    std::uint64_t droppedReads = 0;     ///< NotReady because of a drop-out
    std::uint64_t dropouts = 0;         ///< drop-outs started
    std::uint64_t notReadyReads = 0;    ///< NotReady because no sample was old enough
    std::uint64_t rejectedRecords = 0;  ///< record() calls with a time before the newest sample
    std::uint64_t maxAgeUs = 0;         ///< largest (now - timestampUs) of an Ok read
};

class ImperfectOdometry final : public OdometrySource {
public:
    /// `clock` is the time base of read() (the loop's clock, e.g. the SimClock); it must outlive this.
    ImperfectOdometry(const OdometryImperfections& imperfections, const Clock& clock);

    /// "" when `imperfections` is usable, otherwise one line naming the first bad field.
    [[nodiscard]] static std::string validate(const OdometryImperfections& imperfections);

    /// The true state at time tUs (Clock time base), called at every plant sub-step, times
    /// non-decreasing (a repeated time replaces the sample; an earlier one is rejected, counted).
    /// Record the initial state too, or the first read has nothing to return.
    void record(std::uint64_t tUs, const PlantState& truth);

    /// Ok: the newest recorded sample with time <= now - latency (the newest at or before it when
    /// the latency is not a multiple of the recording step), plus noise, rounded to float, heading
    /// wrapped to [-pi, pi) in double, timestampUs = that sample's time, valid = true.
    /// NotReady (out untouched): during a drop-out, or when no sample is that old yet.
    /// Drop-outs are decided first, at every read: outside one, a read starts one with
    /// probability dropoutProbability, lasting L ~ Exp(dropoutMeanS); the starting read and every
    /// read before start + L are dropped (so at least one read).
    /// Noise: per Ok read, two polar-method pairs from the noise stream, (x, y) then (theta, v);
    /// the noise and drop-out streams are the first and second SplitMix64 outputs of `seed`.
    [[nodiscard]] Status read(OdomSample& out) override;

    /// All imperfections zero: read() returns the sample as SimulatedPlant::read would (float,
    /// heading std::remainder(theta, 2 pi)) and draws no random numbers.
    [[nodiscard]] bool perfect() const { return perfect_; }
    [[nodiscard]] const ImperfectOdometryCounters& counters() const { return counters_; }
    [[nodiscard]] const OdometryImperfections& imperfections() const { return imp_; }
    [[nodiscard]] std::size_t historySize() const { return history_.size(); }

private:
    struct Sample {
        std::uint64_t tUs;
        PlantState state;
    };

    [[nodiscard]] bool inDropout(std::uint64_t nowUs);
    void prune(std::uint64_t nowUs);

    OdometryImperfections imp_;
    const Clock& clock_;
    bool perfect_;
    std::uint64_t latencyUs_;
    std::uint64_t noiseState_;
    std::uint64_t dropoutState_;
    bool dropoutActive_ = false;
    std::uint64_t dropoutEndUs_ = 0;
    std::deque<Sample> history_;
    ImperfectOdometryCounters counters_{};
};

}  // namespace hal::host
