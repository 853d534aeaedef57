// SPDX-License-Identifier: MIT
#pragma once
// The robust jackhammer detector (the product default).
#include <array>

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

    RobustConfig config_;
    // Level.
    SlidingQuantile<1024> floor_;
    int floorPhase_ = 0;
    int frozenHops_ = 0;
    int freezeMaxHops_ = 0;
    // Periodicity.
    float detrendAlpha_ = 0.1f;
    float envMean_ = 0.0f;
    bool envMeanInit_ = false;
    float corrAlpha_ = 0.01f;
    Ring<float, kMaxLagHops> history_;           // detrended envelope
    std::array<float, kMaxLagHops + 1> corr_{};  // exponentially weighted sum d_t d_{t-tau}
    int lagMin_ = 7;
    int lagMax_ = 18;
    // Impulsiveness.
    Ring<HighPassHopEnergy::Hop, 64> crest_;  // per-hop energy and max sub-block energy
    float crestAlpha_ = 0.03f;
    float crestDbSmooth_ = 0.0f;
    float shapeAlpha_ = 0.04f;
    float shapeSmooth_ = 0.0f;
};

}  // namespace earshot::audio
