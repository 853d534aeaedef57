// SPDX-License-Identifier: MIT
// Baseline for the evaluation: a plain energy threshold with hysteresis and delays.
#include "earshot/audio/energy_detector.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
constexpr float kTinyPower = 1.0e-18f;
constexpr float kSnrLimitDb = 120.0f;
}  // namespace

EnergyDetector::EnergyDetector(const EnergyConfig& config) : HopDetector(config), config_(atTimingRate(config)) {
    const EnergyConfig defaults;
    if (!math::isFinite(config.onDb) || !math::isFinite(config.offDb)) {
        config_.onDb = defaults.onDb;
        config_.offDb = defaults.offDb;
        valid_ = false;
    }
    floor_.setWindow(configureTimes(DetectorTimes::of(config), DetectorTimes::of(defaults), 1, kMaxFloorValues));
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
