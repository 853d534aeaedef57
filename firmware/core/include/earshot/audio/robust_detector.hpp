// SPDX-License-Identifier: MIT
#pragma once
// The robust jackhammer detector (the product default).
#include <array>

#include "earshot/audio/envelope_periodicity.hpp"
#include "earshot/audio/high_pass_hop_energy.hpp"
#include "earshot/audio/hop_detector.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/robust_config.hpp"
#include "earshot/audio/sliding_quantile.hpp"
#include "earshot/container/ring.hpp"

namespace earshot::audio {

/// The product's detector: level, periodicity and impulsiveness cues of the high-passed
/// envelope, combined into one score (docs/audio.md).
class RobustDetector : public HopDetector<RobustDetector, HighPassHopEnergy> {
public:
    explicit RobustDetector(const RobustConfig& config = {});

    [[nodiscard]] const RobustConfig& config() const { return config_; }
    void reset();

private:
    friend class HopDetector<RobustDetector, HighPassHopEnergy>;
    void analyseFrame(float framePower, const HighPassHopEnergy::Hop& hop);
    void onEveryHop(const HighPassHopEnergy::Hop& hop, bool fault);

    /// Floor values: 8.2 s at the default decimation (the default window is 6 s).
    static constexpr int kFloorCapacity = 512;
    struct CrestEntry {
        float energy;
        float peakSub;
    };
    RobustConfig config_;
    // Level.
    SlidingQuantile<kFloorCapacity> floor_;
    int floorPhase_ = 0;
    int frozenHops_ = 0;
    int freezeMaxHops_ = 0;
    // Periodicity.
    EnvelopePeriodicity mainBand_;
    EnvelopePeriodicity tiltedPeriod_;
    Ring<float, kMaxFrameHops> tiltedFrame_;  // the tilted band's hop energies of the last frame
    // Impulsiveness.
    Ring<CrestEntry, 64> crest_;  // per-hop energy and max sub-block energy
    float crestAlpha_ = 0.03f;
    float crestDbSmooth_ = 0.0f;
    float shapeAlpha_ = 0.04f;
    float shapeSmooth_ = 0.0f;
    bool stabilityTest_ = true;
    float stabilityAlpha_ = 0.04f;
    int lastPeriod_ = 0;
    float rateStability_ = 0.0f;  ///< one-pole average of "the period moved by at most a hop"
    // Steadiness.
    bool decayTest_ = true;
    float decayAlpha_ = 0.06f;
    float smoothPower_ = 0.0f;
    float periodDecayAlpha_ = 0.06f;
    float periodDecayDb_ = 0.0f;              ///< smoothed energy loss per period [dB]
    Ring<float, 2 * kMaxLagHops> hopEnergy_;  // hop energies of the last two longest periods
    // Confirmation of a young ON state.
    int confirmHops_ = 75;
    int earlyOffHops_ = 10;
    int lowRun_ = 0;
    int onAge_ = 0;
    Ring<float, 64> levelHistory_;  // power above the floor over the last decayWindowMs
    float cachedFloorDb_ = 0.0f;    // floorPower_ = 10^(cachedFloorDb_ / 10): the floor moves every few hops
    float floorPower_ = 1.0f;
};

}  // namespace earshot::audio
