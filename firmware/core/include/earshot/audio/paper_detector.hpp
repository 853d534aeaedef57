// SPDX-License-Identifier: MIT
#pragma once
// The paper's jackhammer detector, exactly as printed.
#include "earshot/audio/detector_config.hpp"
#include "earshot/audio/hop_detector.hpp"
#include "earshot/audio/hop_energy.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/sliding_autocorr.hpp"
#include "earshot/audio/sliding_quantile.hpp"

namespace earshot::audio {

/// The paper's detector, read literally (docs/audio.md):
///   e_t = frame RMS over N samples (frames advance by one hop), E_current = e_t,
///   E_floor = median(e_{t-1} .. e_{t-M}),  SNR_dB = 10 log10(E_current / E_floor)  [RMS ratio,
///   i.e. half the power dB], rho(tau) over the last K values of e, f_peak = max rho in the lag
///   band; ON when SNR_dB >= mu_on and f_peak >= gamma_on (held for the on-delay), OFF when
///   SNR_dB < mu_off and f_peak < gamma_off (held for the off-delay).
/// Guards only where the paper is undefined: E_floor = E_current = 0 (digital silence) gives
/// SNR 0 dB, a zero floor under a non-zero frame gives +60 dB; rho is 0 for a flat envelope and
/// until the window holds 2 * maxLag values.
class PaperDetector : public HopDetector<PaperDetector, HopEnergy> {
public:
    explicit PaperDetector(const DetectorConfig& config = {});

    [[nodiscard]] int frameSamples() const { return timing_.hopSamples * timing_.frameHops; }
    [[nodiscard]] const DetectorConfig& config() const { return config_; }
    void reset();

private:
    friend class HopDetector<PaperDetector, HopEnergy>;
    void analyseFrame(float framePower, const HopEnergy::Hop& hop);

    DetectorConfig config_;
    int lagMin_ = 7;
    int lagMax_ = 25;
    SlidingQuantile<kMaxFloorValues> floor_;
    SlidingAutocorr<kMaxPeriodFrames, kMaxLagHops> period_;
};

}  // namespace earshot::audio
