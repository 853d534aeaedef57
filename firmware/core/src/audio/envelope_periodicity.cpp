// SPDX-License-Identifier: MIT
// Periodicity of an envelope in the blow-rate band. Math: docs/audio.md.
#include "earshot/audio/envelope_periodicity.hpp"

#include <cmath>

namespace earshot::audio {

namespace {
constexpr float kTinyPower = 1.0e-20f;
// Two autocorrelation peaks are distinct when rho between them dips below this fraction of
// the lower one.
constexpr float kDipFraction = 0.5f;
// rho(1) below which the envelope's modulation is faster than the band, and the ramp above it.
constexpr float kFastModulationRho = 0.1f;
constexpr float kFastModulationRamp = 0.2f;

float ramp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
}  // namespace

void EnvelopePeriodicity::configure(float detrendAlpha, float corrAlpha, float lagMinHops, float lagMaxHops,
                                    bool rejectShortPeriods) {
    constexpr float kLowest = 2.0f;
    constexpr auto kHighest = static_cast<float>(kMaxLagHops - 2);
    const float lo = lagMinHops >= kLowest ? (lagMinHops <= kHighest ? lagMinHops : kHighest) : kLowest;  // NaN: 2
    const float hi = lagMaxHops >= lo ? (lagMaxHops <= kHighest ? lagMaxHops : kHighest) : lo;
    lagMinExact_ = lo;
    lagMaxExact_ = hi;
    // Candidates are the lags whose peak can lie in the band at a sub-hop position (within half a
    // hop of it; the exact edges are tested in update()). Without the short-period tests (the
    // reduced configuration) the band is the nearest lags.
    lagMin_ = static_cast<int>(rejectShortPeriods ? std::ceil(lo - 0.5f) : std::round(lo));
    lagMax_ = static_cast<int>(rejectShortPeriods ? std::floor(hi + 0.5f) : std::round(hi));
    lagMin_ = lagMin_ < 2 ? 2 : (lagMin_ > kMaxLagHops - 2 ? kMaxLagHops - 2 : lagMin_);
    lagMax_ = lagMax_ < lagMin_ ? lagMin_ : (lagMax_ > kMaxLagHops - 2 ? kMaxLagHops - 2 : lagMax_);
    detrendAlpha_ = detrendAlpha;
    corrAlpha_ = corrAlpha;
    rejectShortPeriods_ = rejectShortPeriods;
    reset();
}

void EnvelopePeriodicity::reset() {
    mean_ = 0.0f;
    meanInit_ = false;
    history_.clear();
    corr_.fill(0.0f);
}

EnvelopePeriodicity::Cue EnvelopePeriodicity::update(float envelope) {
    if (!meanInit_) {
        mean_ = envelope;
        meanInit_ = true;
    }
    mean_ += detrendAlpha_ * (envelope - mean_);
    const float detrended = envelope - mean_;
    const int lags = lagMax_ + 1;
    const float keep = 1.0f - corrAlpha_;
    corr_[0] = keep * corr_[0] + corrAlpha_ * detrended * detrended;
    for (int tau = 1; tau <= lags; ++tau) {
        float past = 0.0f;
        if (tau <= history_.size()) {
            past = history_.fromNewest(tau - 1);
        }
        corr_[static_cast<std::size_t>(tau)] =
            keep * corr_[static_cast<std::size_t>(tau)] + corrAlpha_ * detrended * past;
    }
    history_.push(detrended);

    Cue cue{0.0f, 0.0f, 0};
    const float r0 = corr_[0];
    if (r0 > kTinyPower) {
        const float inv = 1.0f / r0;
        // Local peaks of rho from lag 2 up: a period below the band (an engine's firing rate
        // above 36 Hz) repeats at in-band multiples, and is then the envelope's real period.
        std::array<int, kMaxLagHops> peakLags{};
        int peakCount = 0;
        for (int tau = 2; tau <= lagMax_; ++tau) {
            const auto lag = static_cast<std::size_t>(tau);
            if (corr_[lag] >= corr_[lag - 1] && corr_[lag] >= corr_[lag + 1] && corr_[lag] > 0.0f) {
                peakLags[static_cast<std::size_t>(peakCount++)] = tau;
            }
        }
        for (int p = 0; p < peakCount; ++p) {
            const int tau = peakLags[static_cast<std::size_t>(p)];
            if (tau < lagMin_) {
                continue;
            }
            const auto lag = static_cast<std::size_t>(tau);
            // The band edges hold for the peak's sub-hop position (the vertex of the parabola
            // through its neighbours): a 37 Hz modulation peaks at 6.7 hops, below the band,
            // though its nearest lag, 7, is inside.
            if (rejectShortPeriods_) {
                const float left = corr_[lag - 1];
                const float right = corr_[lag + 1];
                const float curvature = left - 2.0f * corr_[lag] + right;
                const float vertex = curvature < 0.0f ? static_cast<float>(tau) + 0.5f * (left - right) / curvature
                                                      : static_cast<float>(tau);
                if (vertex < lagMinExact_ || vertex > lagMaxExact_) {
                    continue;
                }
            }
            const float r = corr_[lag] * inv;
            // A real period T has rho(T) high and rho(T/2) low: the prominence test rejects
            // slow envelopes and sub-harmonics.
            const std::size_t half = lag / 2;
            float rHalf = corr_[half] * inv;
            if ((tau & 1) != 0) {
                rHalf = 0.5f * (rHalf + corr_[half + 1] * inv);
            }
            float rSub = rHalf > 0.0f ? rHalf : 0.0f;
            // ... and no other peak closer than the band's shortest period: a comb of peaks
            // spaced less than lagMin apart is an envelope period below the band (an engine
            // firing at 36-125 Hz) whose multiples fall in the band. Only a peak separated
            // from T by a real dip counts (a shoulder of the same peak does not).
            for (int q = 0; q < peakCount && rejectShortPeriods_; ++q) {
                const int other = peakLags[static_cast<std::size_t>(q)];
                const int gap = other > tau ? other - tau : tau - other;
                if (gap == 0 || static_cast<float>(gap) >= lagMinExact_ - 0.5f) {  // gaps of whole hops
                    continue;
                }
                const float rOther = corr_[static_cast<std::size_t>(other)] * inv;
                float dip = rOther;
                for (int l = (other < tau ? other : tau) + 1; l < (other > tau ? other : tau); ++l) {
                    const float v = corr_[static_cast<std::size_t>(l)] * inv;
                    dip = v < dip ? v : dip;
                }
                const float lower = rOther < r ? rOther : r;
                if (dip < kDipFraction * lower && rOther > rSub) {
                    rSub = rOther;
                }
            }
            const float prominence = r - rSub;
            if (prominence > cue.periodicity) {
                cue = Cue{prominence, 0.5f * (r + rHalf), tau};
            }
        }
    }

    // An envelope dominated by modulation faster than the band (an engine firing at 60-125
    // Hz) decorrelates within a hop, while frames that overlap by half keep rho(1) of a blow
    // train or of noise near 0.5 or above.
    if (rejectShortPeriods_ && r0 > kTinyPower) {
        const float rho1 = corr_[1] / r0;
        cue.periodicity *= ramp01((rho1 - kFastModulationRho) / kFastModulationRamp);
    }
    return cue;
}

}  // namespace earshot::audio
