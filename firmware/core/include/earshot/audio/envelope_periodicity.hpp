// SPDX-License-Identifier: MIT
#pragma once
// Periodicity of an envelope in the blow-rate band (the robust detector's periodicity cue).
#include <array>

#include "earshot/audio/limits.hpp"
#include "earshot/container/ring.hpp"

namespace earshot::audio {

/// Periodicity of a band's envelope, one value a hop (docs/audio.md): the envelope detrended by
/// a one-pole mean, an exponentially weighted autocorrelation over lags 0..lagMax + 1, and the
/// most prominent local peak of rho in [lagMin, lagMax].
class EnvelopePeriodicity {
public:
    struct Cue {
        float periodicity;  ///< prominence of the chosen peak, rho(T) - max(0, rho of its sub-periods)
        float shape;        ///< (rho(T) + rho(T/2)) / 2 at the chosen peak
        int periodHops;     ///< T, 0 when no peak
    };
    /// alphas are per-hop one-pole coefficients; the band is [lagMinHops, lagMaxHops] in hops
    /// (fractional), clamped to [2, kMaxLagHops - 2] (a non-finite edge takes the nearest bound).
    void configure(float detrendAlpha, float corrAlpha, float lagMinHops, float lagMaxHops, bool rejectShortPeriods);
    void reset();
    Cue update(float envelope);

private:
    float detrendAlpha_ = 0.1f;
    float corrAlpha_ = 0.02f;
    int lagMin_ = 7;
    int lagMax_ = 18;
    float lagMinExact_ = 7.0f;
    float lagMaxExact_ = 18.0f;
    bool rejectShortPeriods_ = true;
    float mean_ = 0.0f;
    bool meanInit_ = false;
    Ring<float, kMaxLagHops> history_;           // detrended envelope
    std::array<float, kMaxLagHops + 1> corr_{};  // exponentially weighted sum d_t d_{t-tau}
};

}  // namespace earshot::audio
