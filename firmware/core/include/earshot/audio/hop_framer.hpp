// SPDX-License-Identifier: MIT
#pragma once
// Per-hop bookkeeping every detector shares: fault hops, fail-safe, frames, the report.
#include <cstdint>

#include "earshot/audio/config_check.hpp"
#include "earshot/audio/delayed_hysteresis.hpp"
#include "earshot/audio/detector_times.hpp"
#include "earshot/audio/fail_safe.hpp"
#include "earshot/audio/hop_report.hpp"
#include "earshot/audio/hop_timing.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/container/ring.hpp"

namespace earshot::audio {

/// What every detector does around its analysis, once per hop: counts samples, flags fault
/// hops, steps the fail-safe, keeps the last frameHops hop energies (a frame = the last frameHops
/// valid hops) and builds the report. Not a template, so this code exists once in the firmware.
class HopFramer {
public:
    [[nodiscard]] int hopSamples() const { return timing_.hopSamples; }
    [[nodiscard]] int sampleRateHz() const { return timing_.sampleRateHz; }
    [[nodiscard]] std::uint8_t state() const { return state_; }
    [[nodiscard]] bool valid() const { return valid_; }
    [[nodiscard]] std::uint32_t faultCount() const { return failSafe_.faults(); }

protected:
    struct HopStatus {
        bool fault;        ///< the hop saw invalid or missing input
        bool frameReady;   ///< a frame of frameHops valid hops ends with this hop
        float framePower;  ///< its mean power (when frameReady)
    };
    HopFramer(int sampleRateHz, float hopMs, float frameMs)
        : timing_(HopTiming::make(sampleRateHz, hopMs, frameMs)), valid_(timing_.valid) {
        hopEnergy_.setWindow(timing_.frameHops);
    }
    /// The config with the sample rate of the time base (clamped to the supported range).
    template <class Config>
    [[nodiscard]] Config atTimingRate(Config config) const {
        config.sampleRateHz = timing_.sampleRateHz;
        return config;
    }
    /// The validation every config shares: non-finite times fall back to the defaults (and clear
    /// valid_); configures the gate and the fail-safe. Returns the floor window in values, one
    /// value per floorDecimation hops, clamped to [1, floorCapacity] (clears valid_ if clamped).
    /// Always inlined: the Robust constructor is the firmware's deepest stack path, and an
    /// out-of-line call adds its frame to it.
    [[gnu::always_inline]] int configureTimes(const DetectorTimes& times, const DetectorTimes& defaults,
                                              int floorDecimation, int floorCapacity) {
        using detail::clampCount;
        using detail::finiteOr;
        gate_.configure(timing_.hops(finiteOr(times.onDelayMs, defaults.onDelayMs, valid_)),
                        timing_.hops(finiteOr(times.offDelayMs, defaults.offDelayMs, valid_)));
        failSafe_.configure(timing_.hops(finiteOr(times.faultTimeoutMs, defaults.faultTimeoutMs, valid_)),
                            timing_.hops(finiteOr(times.faultRecoverMs, defaults.faultRecoverMs, valid_)));
        const float floorMs = finiteOr(times.floorWindowS, defaults.floorWindowS, valid_) * 1000.0f;
        return clampCount(timing_.hops(floorMs / static_cast<float>(floorDecimation)), 1, floorCapacity, valid_);
    }
    /// Ends the hop whose sum of squares is hopEnergy (the fail-safe steps before the analysis).
    HopStatus endHop(float hopEnergy);
    /// The report of the hop just ended: the last cues, the gate's state unless the fail-safe
    /// forces ON.
    HopReport report(bool fault);
    void resetFraming();

    // Widest members first, the flags last: no padding inside (the firmware's RAM is tight).
    std::uint64_t samples_ = 0;
    HopReport last_{};                      ///< cues of the last analysed frame (held through fault hops)
    Ring<float, kMaxFrameHops> hopEnergy_;  // last frameHops hop energies
    HopTiming timing_;
    int hopFill_ = 0;           // samples of the hop being filled
    int hopsSinceInvalid_ = 0;  // valid hops since the last fault hop (frames need frameHops)
    DelayedHysteresis gate_;
    FailSafe failSafe_;
    bool valid_ = true;
    bool hopInvalid_ = false;  // the hop being filled saw invalid or missing input
    std::uint8_t state_ = 0;
};

}  // namespace earshot::audio
