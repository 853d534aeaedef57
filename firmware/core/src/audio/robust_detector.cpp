// SPDX-License-Identifier: MIT
// The robust jackhammer detector (the product default). Math: docs/audio.md.
#include "earshot/audio/robust_detector.hpp"

#include <cmath>

#include "earshot/audio/config_check.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
constexpr float kTinyPower = 1.0e-20f;
constexpr float kSnrLimitDb = 120.0f;

// Linear ramp from 0 at lo to 1 at hi.
float ramp(float x, float lo, float hi) {
    if (!(hi > lo)) {
        return x >= hi ? 1.0f : 0.0f;
    }
    return math::clampFinite((x - lo) / (hi - lo), 0.0f, 1.0f);
}

// Smoothing coefficient of a one-pole average with time constant tauMs, updated once per hop.
float alphaFor(float tauMs, float hopMs) {
    if (!(tauMs > hopMs)) {
        return 1.0f;
    }
    return 1.0f - std::exp(-hopMs / tauMs);
}
}  // namespace

RobustDetector::RobustDetector(const RobustConfig& config) : HopDetector(config), config_(atTimingRate(config)) {
    using detail::clampCount;
    using detail::finiteOr;
    const RobustConfig d;
    const float rate = static_cast<float>(timing_.sampleRateHz);
    const float hopMs = 1000.0f * static_cast<float>(timing_.hopSamples) / rate;
    // Every float field: finite or default.
    float* fields[] = {
        &config_.highPassHz,     &config_.floorWindowS,  &config_.floorQuantile, &config_.floorFreezeMaxS,
        &config_.snrLowDb,       &config_.snrHighDb,     &config_.detrendMs,     &config_.periodTauMs,
        &config_.lagMinMs,       &config_.lagMaxMs,      &config_.periodLow,     &config_.periodHigh,
        &config_.crestWindowMs,  &config_.crestTauMs,    &config_.crestLowDb,    &config_.crestHighDb,
        &config_.shapeLow,       &config_.shapeHigh,     &config_.shapeTauMs,    &config_.scoreOn,
        &config_.scoreOff,       &config_.onDelayMs,     &config_.offDelayMs,    &config_.silenceDbfs,
        &config_.faultTimeoutMs, &config_.faultRecoverMs};
    const float defaults[] = {d.highPassHz,    d.floorWindowS, d.floorQuantile, d.floorFreezeMaxS, d.snrLowDb,
                              d.snrHighDb,     d.detrendMs,    d.periodTauMs,   d.lagMinMs,        d.lagMaxMs,
                              d.periodLow,     d.periodHigh,   d.crestWindowMs, d.crestTauMs,      d.crestLowDb,
                              d.crestHighDb,   d.shapeLow,     d.shapeHigh,     d.shapeTauMs,      d.scoreOn,
                              d.scoreOff,      d.onDelayMs,    d.offDelayMs,    d.silenceDbfs,     d.faultTimeoutMs,
                              d.faultRecoverMs};
    static_assert(sizeof(fields) / sizeof(fields[0]) == sizeof(defaults) / sizeof(defaults[0]));
    for (std::size_t i = 0; i < sizeof(defaults) / sizeof(defaults[0]); ++i) {
        *fields[i] = finiteOr(*fields[i], defaults[i], valid_);
    }
    front_.highPass = Biquad::highPass(config_.highPassHz, rate);
    constexpr int kSubBlocks = HighPassHopEnergy::kSubBlocks;
    front_.subSamples = timing_.hopSamples / kSubBlocks < 1 ? 1 : timing_.hopSamples / kSubBlocks;

    if (config_.floorDecimation < 1) {
        config_.floorDecimation = 1;
        valid_ = false;
    }
    floor_.setWindow(configureTimes(DetectorTimes::of(config_), DetectorTimes::of(d), config_.floorDecimation, 1024));
    freezeMaxHops_ = timing_.hops(config_.floorFreezeMaxS * 1000.0f, 0);

    detrendAlpha_ = alphaFor(config_.detrendMs, hopMs);
    corrAlpha_ = alphaFor(config_.periodTauMs, hopMs);
    lagMin_ = clampCount(timing_.hops(config_.lagMinMs), 2, kMaxLagHops - 1, valid_);
    lagMax_ = clampCount(timing_.hops(config_.lagMaxMs), lagMin_, kMaxLagHops - 1, valid_);

    crest_.setWindow(clampCount(timing_.hops(config_.crestWindowMs), 1, crest_.capacity(), valid_));
    crestAlpha_ = alphaFor(config_.crestTauMs, hopMs);
    shapeAlpha_ = alphaFor(config_.shapeTauMs, hopMs);
    reset();
}

void RobustDetector::reset() {
    resetStream();
    floor_.clear();
    floorPhase_ = 0;
    frozenHops_ = 0;
    envMean_ = 0.0f;
    envMeanInit_ = false;
    history_.clear();
    corr_.fill(0.0f);
    crest_.clear();
    crestDbSmooth_ = 0.0f;
    shapeSmooth_ = 0.0f;
}

void RobustDetector::analyseFrame(float framePower, const HighPassHopEnergy::Hop& hop) {
    // --- Periodicity: detrended RMS envelope, exponentially weighted autocorrelation.
    const float env = std::sqrt(framePower);
    if (!envMeanInit_) {
        envMean_ = env;
        envMeanInit_ = true;
    }
    envMean_ += detrendAlpha_ * (env - envMean_);
    const float detrended = env - envMean_;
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

    float periodicity = 0.0f;
    float shape = 0.0f;
    const float r0 = corr_[0];
    if (r0 > kTinyPower) {
        const float inv = 1.0f / r0;
        for (int tau = lagMin_; tau <= lagMax_; ++tau) {
            const auto lag = static_cast<std::size_t>(tau);
            const float r = corr_[lag] * inv;
            const float before = corr_[lag - 1] * inv;
            const float after = corr_[lag + 1] * inv;
            if (r < before || r < after) {
                continue;  // not a local peak
            }
            // A real period T has rho(T) high and rho(T/2) low: the prominence test rejects
            // slow envelopes and sub-harmonics.
            const std::size_t half = lag / 2;
            float rHalf = corr_[half] * inv;
            if ((tau & 1) != 0) {
                rHalf = 0.5f * (rHalf + corr_[half + 1] * inv);
            }
            const float prominence = r - (rHalf > 0.0f ? rHalf : 0.0f);
            if (prominence > periodicity) {
                periodicity = prominence;
                shape = 0.5f * (r + rHalf);
            }
        }
    }

    // --- Impulsiveness: crest of the 1 ms envelope (max / mean sub-block power) over a window.
    crest_.push(hop);
    const int crestCount = crest_.size();
    float peak = 0.0f;
    float energy = 0.0f;
    for (int i = 0; i < crestCount; ++i) {  // storage order: a fixed float summation order
        const HighPassHopEnergy::Hop& h = crest_.slot(i);
        peak = h.peakSub > peak ? h.peakSub : peak;
        energy += h.energy;
    }
    float crestDb = 0.0f;
    if (energy > kTinyPower) {
        const float peakPower = peak / static_cast<float>(front_.subSamples);
        const float meanPower = energy / static_cast<float>(crestCount * timing_.hopSamples);
        crestDb = 10.0f * std::log10(peakPower / meanPower + kTinyPower);
    }
    crestDbSmooth_ += crestAlpha_ * (crestDb - crestDbSmooth_);

    // --- Level: power dB of the high-passed signal over the crest window (about one blow
    // period or more, so single blows do not make it flicker) over a low-percentile floor.
    const float windowPower = energy / static_cast<float>((crestCount > 0 ? crestCount : 1) * timing_.hopSamples);
    const float levelDb = 10.0f * std::log10(windowPower + kTinyPower);
    const bool silent = levelDb < config_.silenceDbfs;
    const float levelForFloor = silent ? config_.silenceDbfs : levelDb;
    const float floorDb = floor_.size() > 0 ? floor_.quantile(config_.floorQuantile) : levelForFloor;
    const float snrDb = math::clampFinite(levelDb - floorDb, -kSnrLimitDb, kSnrLimitDb);
    // Floor frozen while ON (so the target cannot become the floor), but never for longer
    // than floorFreezeMaxS (so a level change cannot latch it).
    const bool frozen = gate_.state() != 0 && frozenHops_ < freezeMaxHops_;
    frozenHops_ = gate_.state() != 0 ? frozenHops_ + 1 : 0;
    if (!frozen) {
        if (++floorPhase_ >= config_.floorDecimation) {
            floorPhase_ = 0;
            floor_.push(levelForFloor);
        }
    }

    // --- Combined score: all three cues must agree (fuzzy AND = min).
    const float sLevel = ramp(snrDb, config_.snrLowDb, config_.snrHighDb);
    const float sPeriod = ramp(periodicity, config_.periodLow, config_.periodHigh);
    const float sCrest = ramp(crestDbSmooth_, config_.crestLowDb, config_.crestHighDb);
    shapeSmooth_ += shapeAlpha_ * (shape - shapeSmooth_);
    const float sShape = ramp(shapeSmooth_, config_.shapeLow, config_.shapeHigh);
    const float sImpulse = sCrest < sShape ? sCrest : sShape;
    float score = sLevel < sPeriod ? sLevel : sPeriod;
    score = sImpulse < score ? sImpulse : score;
    if (silent) {
        score = 0.0f;
    }
    gate_.step(score >= config_.scoreOn, score < config_.scoreOff);

    last_.snrDb = snrDb;
    last_.periodicity = periodicity;
    last_.impulsiveness = crestDbSmooth_;
    last_.score = score;
    last_.rms = env;
    last_.shape = shapeSmooth_;
    last_.floorRms = std::sqrt(std::pow(10.0f, 0.1f * floorDb));
}

}  // namespace earshot::audio
