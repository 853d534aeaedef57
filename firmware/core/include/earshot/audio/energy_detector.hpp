// SPDX-License-Identifier: MIT
#pragma once
// The energy-threshold baseline detector (for the evaluation only).
#include "earshot/audio/energy_config.hpp"
#include "earshot/audio/hop_detector.hpp"
#include "earshot/audio/hop_energy.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/sliding_quantile.hpp"

namespace earshot::audio {

/// Power-dB level over a median floor with hysteresis and delays (EnergyConfig).
class EnergyDetector : public HopDetector<EnergyDetector, HopEnergy> {
public:
    explicit EnergyDetector(const EnergyConfig& config = {});
    void reset();

private:
    friend class HopDetector<EnergyDetector, HopEnergy>;
    void analyseFrame(float framePower, const HopEnergy::Hop& hop);

    EnergyConfig config_;
    SlidingQuantile<kMaxFloorValues> floor_;
};

}  // namespace earshot::audio
