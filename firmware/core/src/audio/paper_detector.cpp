// SPDX-License-Identifier: MIT
// The paper's detector, exactly as printed (see paper_detector.hpp and docs/audio.md).
#include "earshot/audio/paper_detector.hpp"

#include <cmath>

#include "earshot/audio/config_check.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
constexpr float kTinyRms = 1.0e-9f;  // below this an RMS counts as exactly zero
constexpr float kSnrLimitDb = 60.0f;
}  // namespace

PaperDetector::PaperDetector(const DetectorConfig& config) : HopDetector(config), config_(atTimingRate(config)) {
    using detail::clampCount;
    using detail::finiteOr;
    const DetectorConfig defaults;
    config_.snrOnDb = finiteOr(config.snrOnDb, defaults.snrOnDb, valid_);
    config_.snrOffDb = finiteOr(config.snrOffDb, defaults.snrOffDb, valid_);
    config_.periodOn = finiteOr(config.periodOn, defaults.periodOn, valid_);
    config_.periodOff = finiteOr(config.periodOff, defaults.periodOff, valid_);
    const int floorValues = configureTimes(DetectorTimes::of(config), DetectorTimes::of(defaults), 1, kMaxFloorValues);
    const int periodValues =
        clampCount(timing_.hops(finiteOr(config.periodWindowS, defaults.periodWindowS, valid_) * 1000.0f), 8,
                   kMaxPeriodFrames, valid_);
    lagMin_ = clampCount(timing_.hops(finiteOr(config.lagMinMs, defaults.lagMinMs, valid_)), 1, kMaxLagHops, valid_);
    const int lagLimit = periodValues / 2 < kMaxLagHops ? periodValues / 2 : kMaxLagHops;
    lagMax_ = clampCount(timing_.hops(finiteOr(config.lagMaxMs, defaults.lagMaxMs, valid_)), lagMin_, lagLimit, valid_);
    if (lagMin_ > lagMax_) {
        lagMin_ = lagMax_;
        valid_ = false;
    }
    floor_.setWindow(floorValues);
    period_.configure(periodValues, lagMax_);
    reset();
}

void PaperDetector::reset() {
    resetStream();
    floor_.clear();
    period_.reset();
}

void PaperDetector::analyseFrame(float framePower, const HopEnergy::Hop& /*hop*/) {
    const float rms = std::sqrt(framePower);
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
    last_.snrDb = snrDb;
    last_.periodicity = fPeak;
    last_.rms = rms;
    last_.floorRms = floorRms;
}

}  // namespace earshot::audio
