// SPDX-License-Identifier: MIT
// The paper's detector, exactly as printed (see detector.hpp and docs/audio.md).
#include <cmath>

#include "earshot/audio/detector.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
constexpr float kTinyRms = 1.0e-9f;  // below this an RMS counts as exactly zero
constexpr float kSnrLimitDb = 60.0f;

// Keeps a finite value, else the default (and records that the config was invalid).
float finiteOr(float value, float fallback, bool& valid) {
    if (math::isFinite(value)) {
        return value;
    }
    valid = false;
    return fallback;
}

int clampCount(int n, int lo, int hi, bool& valid) {
    if (n < lo) {
        valid = false;
        return lo;
    }
    if (n > hi) {
        valid = false;
        return hi;
    }
    return n;
}
}  // namespace

PaperDetector::PaperDetector(const DetectorConfig& config) : config_(config) {
    const DetectorConfig defaults;
    timing_ = HopTiming::make(config.sampleRateHz, config.hopMs, config.frameMs);
    valid_ = timing_.valid;
    config_.sampleRateHz = timing_.sampleRateHz;
    config_.snrOnDb = finiteOr(config.snrOnDb, defaults.snrOnDb, valid_);
    config_.snrOffDb = finiteOr(config.snrOffDb, defaults.snrOffDb, valid_);
    config_.periodOn = finiteOr(config.periodOn, defaults.periodOn, valid_);
    config_.periodOff = finiteOr(config.periodOff, defaults.periodOff, valid_);
    const int floorValues =
        clampCount(timing_.hops(finiteOr(config.floorWindowS, defaults.floorWindowS, valid_) * 1000.0f),
                   1, kMaxFloorValues, valid_);
    const int periodValues =
        clampCount(timing_.hops(finiteOr(config.periodWindowS, defaults.periodWindowS, valid_) * 1000.0f),
                   8, kMaxPeriodFrames, valid_);
    lagMin_ = clampCount(timing_.hops(finiteOr(config.lagMinMs, defaults.lagMinMs, valid_)), 1,
                         kMaxLagHops, valid_);
    const int lagLimit = periodValues / 2 < kMaxLagHops ? periodValues / 2 : kMaxLagHops;
    lagMax_ = clampCount(timing_.hops(finiteOr(config.lagMaxMs, defaults.lagMaxMs, valid_)), lagMin_,
                         lagLimit, valid_);
    if (lagMin_ > lagMax_) {
        lagMin_ = lagMax_;
        valid_ = false;
    }
    floor_.setWindow(floorValues);
    period_.configure(periodValues, lagMax_);
    gate_.configure(timing_.hops(finiteOr(config.onDelayMs, defaults.onDelayMs, valid_)),
                    timing_.hops(finiteOr(config.offDelayMs, defaults.offDelayMs, valid_)));
    failSafe_.configure(timing_.hops(finiteOr(config.faultTimeoutMs, defaults.faultTimeoutMs, valid_)),
                        timing_.hops(finiteOr(config.faultRecoverMs, defaults.faultRecoverMs, valid_)));
    reset();
}

void PaperDetector::reset() {
    hopSumSq_ = 0.0f;
    hopFill_ = 0;
    hopInvalid_ = false;
    samples_ = 0;
    hopEnergy_.fill(0.0f);
    hopEnergyHead_ = 0;
    hopsSinceInvalid_ = 0;
    floor_.clear();
    period_.reset();
    gate_.reset();
    failSafe_.reset();
    state_ = 0;
    lastSnrDb_ = 0.0f;
    lastPeriod_ = 0.0f;
    lastRms_ = 0.0f;
    lastFloor_ = 0.0f;
}

HopReport PaperDetector::finishHop() {
    samples_ += static_cast<std::uint64_t>(hopFill_);
    hopFill_ = 0;
    const bool fault = hopInvalid_;
    hopInvalid_ = false;
    const float hopEnergy = hopSumSq_;
    hopSumSq_ = 0.0f;

    const bool failSafeOn = failSafe_.step(fault);
    if (fault) {
        hopsSinceInvalid_ = 0;  // the next frameHops frames would contain the bad hop
    } else {
        hopEnergy_[static_cast<std::size_t>(hopEnergyHead_)] = hopEnergy;
        hopEnergyHead_ = hopEnergyHead_ + 1 == timing_.frameHops ? 0 : hopEnergyHead_ + 1;
        if (hopsSinceInvalid_ < timing_.frameHops) {
            ++hopsSinceInvalid_;
        }
    }

    if (!fault && hopsSinceInvalid_ >= timing_.frameHops) {
        float frameEnergy = 0.0f;
        for (int i = 0; i < timing_.frameHops; ++i) {
            frameEnergy += hopEnergy_[static_cast<std::size_t>(i)];
        }
        const float rms = std::sqrt(frameEnergy / static_cast<float>(timing_.hopSamples * timing_.frameHops));
        // E_floor is the median of the M frames BEFORE this one.
        float snrDb = 0.0f;
        float floorRms = rms;
        if (floor_.size() > 0) {
            floorRms = floor_.median();
            if (floorRms <= kTinyRms) {
                snrDb = rms <= kTinyRms ? 0.0f : kSnrLimitDb;  // 0/0 is undefined: call it 0 dB
            } else if (rms <= kTinyRms) {
                snrDb = -kSnrLimitDb;
            } else {
                snrDb = math::clampFinite(10.0f * std::log10(rms / floorRms), -kSnrLimitDb, kSnrLimitDb);
            }
        }
        floor_.push(rms);
        period_.push(rms);
        float fPeak = 0.0f;
        if (period_.size() >= 2 * lagMax_) {
            fPeak = period_.maxRho(lagMin_, lagMax_);
        }
        const bool onCondition = snrDb >= config_.snrOnDb && fPeak >= config_.periodOn;
        const bool offCondition = snrDb < config_.snrOffDb && fPeak < config_.periodOff;
        gate_.step(onCondition, offCondition);
        lastSnrDb_ = snrDb;
        lastPeriod_ = fPeak;
        lastRms_ = rms;
        lastFloor_ = floorRms;
    }
    state_ = failSafeOn ? 1 : gate_.state();

    HopReport r{};
    r.endSample = samples_;
    r.state = state_;
    r.snrDb = lastSnrDb_;
    r.periodicity = lastPeriod_;
    r.impulsiveness = 0.0f;
    r.score = 0.0f;
    r.fault = failSafeOn ? 2 : (fault ? 1 : 0);
    r.rms = lastRms_;
    r.floorRms = lastFloor_;
    return r;
}

}  // namespace earshot::audio
