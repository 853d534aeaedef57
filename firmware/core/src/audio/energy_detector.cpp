// SPDX-License-Identifier: MIT
// Baseline for the evaluation: a plain energy threshold with hysteresis and delays.
#include <cmath>

#include "earshot/audio/detector.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

using detail::finiteOr;

namespace {
constexpr float kTinyPower = 1.0e-18f;
constexpr float kSnrLimitDb = 120.0f;
}  // namespace

EnergyDetector::EnergyDetector(const EnergyConfig& config)
    : HopDetector(config.sampleRateHz, config.hopMs, config.frameMs), config_(config) {
    const EnergyConfig defaults;
    config_.sampleRateHz = timing_.sampleRateHz;
    if (!math::isFinite(config.onDb) || !math::isFinite(config.offDb)) {
        config_.onDb = defaults.onDb;
        config_.offDb = defaults.offDb;
        valid_ = false;
    }
    // Non-finite times fall back to the defaults and flag the config, as in the other detectors
    // (a NaN fault timeout used to become a 1-hop fail-safe, silently).
    int floorValues = timing_.hops(finiteOr(config.floorWindowS, defaults.floorWindowS, valid_) * 1000.0f);
    if (floorValues > kMaxFloorValues) {
        floorValues = kMaxFloorValues;
        valid_ = false;
    }
    floor_.setWindow(floorValues);
    gate_.configure(timing_.hops(finiteOr(config.onDelayMs, defaults.onDelayMs, valid_)),
                    timing_.hops(finiteOr(config.offDelayMs, defaults.offDelayMs, valid_)));
    failSafe_.configure(timing_.hops(finiteOr(config.faultTimeoutMs, defaults.faultTimeoutMs, valid_)),
                        timing_.hops(finiteOr(config.faultRecoverMs, defaults.faultRecoverMs, valid_)));
    reset();
}

void EnergyDetector::reset() {
    resetStream();
    floor_.clear();
}

void EnergyDetector::analyseFrame(float framePower, const HopEnergy::Hop& /*hop*/) {
    const float levelDb = 10.0f * std::log10(framePower + kTinyPower);
    const float floorDb = floor_.size() > 0 ? floor_.median() : levelDb;
    const float snrDb = math::clampFinite(levelDb - floorDb, -kSnrLimitDb, kSnrLimitDb);
    floor_.push(levelDb);
    gate_.step(snrDb >= config_.onDb, snrDb < config_.offDb);
    last_.snrDb = snrDb;
    last_.rms = std::sqrt(framePower);
    last_.floorRms = std::pow(10.0f, 0.05f * floorDb);
}

}  // namespace earshot::audio
