// SPDX-License-Identifier: MIT
// Baseline for the evaluation: a plain energy threshold with hysteresis and delays.
#include <cmath>

#include "earshot/audio/detector.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {
constexpr float kTinyPower = 1.0e-18f;
constexpr float kSnrLimitDb = 120.0f;
}  // namespace

EnergyDetector::EnergyDetector(const EnergyConfig& config) : config_(config) {
    const EnergyConfig defaults;
    timing_ = HopTiming::make(config.sampleRateHz, config.hopMs, config.frameMs);
    valid_ = timing_.valid;
    config_.sampleRateHz = timing_.sampleRateHz;
    if (!math::isFinite(config.onDb) || !math::isFinite(config.offDb)) {
        config_.onDb = defaults.onDb;
        config_.offDb = defaults.offDb;
        valid_ = false;
    }
    int floorValues = timing_.hops(config.floorWindowS * 1000.0f);
    if (floorValues > kMaxFloorValues) {
        floorValues = kMaxFloorValues;
        valid_ = false;
    }
    floor_.setWindow(floorValues);
    gate_.configure(timing_.hops(config.onDelayMs), timing_.hops(config.offDelayMs));
    failSafe_.configure(timing_.hops(config.faultTimeoutMs), timing_.hops(config.faultRecoverMs));
    reset();
}

void EnergyDetector::reset() {
    hopSumSq_ = 0.0f;
    hopFill_ = 0;
    hopInvalid_ = false;
    samples_ = 0;
    hopEnergy_.fill(0.0f);
    hopEnergyHead_ = 0;
    hopsSinceInvalid_ = 0;
    floor_.clear();
    gate_.reset();
    failSafe_.reset();
    state_ = 0;
    last_ = HopReport{};
}

HopReport EnergyDetector::finishHop() {
    samples_ += static_cast<std::uint64_t>(hopFill_);
    hopFill_ = 0;
    const bool fault = hopInvalid_;
    hopInvalid_ = false;
    const float hopEnergy = hopSumSq_;
    hopSumSq_ = 0.0f;
    const bool failSafeOn = failSafe_.step(fault);
    if (fault) {
        hopsSinceInvalid_ = 0;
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
        const float power = frameEnergy / static_cast<float>(timing_.hopSamples * timing_.frameHops);
        const float levelDb = 10.0f * std::log10(power + kTinyPower);
        const float floorDb = floor_.size() > 0 ? floor_.median() : levelDb;
        const float snrDb = math::clampFinite(levelDb - floorDb, -kSnrLimitDb, kSnrLimitDb);
        floor_.push(levelDb);
        gate_.step(snrDb >= config_.onDb, snrDb < config_.offDb);
        last_.snrDb = snrDb;
        last_.rms = std::sqrt(power);
        last_.floorRms = std::pow(10.0f, 0.05f * floorDb);
    }
    state_ = failSafeOn ? 1 : gate_.state();
    HopReport r = last_;
    r.endSample = samples_;
    r.state = state_;
    r.fault = failSafeOn ? 2 : (fault ? 1 : 0);
    return r;
}

}  // namespace earshot::audio
