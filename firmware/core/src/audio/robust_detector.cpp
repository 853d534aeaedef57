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
// The crest above the floor needs the window's mean at least this far above the floor (-10 dB
// SNR); below, the plain crest is used.
constexpr float kCrestMinExcess = 0.1f;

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
    float* fields[] = {&config_.highPassHz,       &config_.floorWindowS,      &config_.floorQuantile,
                       &config_.floorFreezeMaxS,  &config_.snrLowDb,          &config_.snrHighDb,
                       &config_.detrendMs,        &config_.periodTauMs,       &config_.lagMinMs,
                       &config_.lagMaxMs,         &config_.periodLow,         &config_.periodHigh,
                       &config_.crestWindowMs,    &config_.crestTauMs,        &config_.crestLowDb,
                       &config_.crestHighDb,      &config_.shapeLow,          &config_.shapeHigh,
                       &config_.shapeTauMs,       &config_.scoreOn,           &config_.scoreOff,
                       &config_.onDelayMs,        &config_.offDelayMs,        &config_.silenceDbfs,
                       &config_.faultTimeoutMs,   &config_.faultRecoverMs,    &config_.decayWindowMs,
                       &config_.decayLowDb,       &config_.decayHighDb,       &config_.decaySmoothMs,
                       &config_.periodDecayLowDb, &config_.periodDecayHighDb, &config_.periodDecaySmoothMs,
                       &config_.confirmMs,        &config_.earlyOffMs,        &config_.earlyOffScore,
                       &config_.stabilityTauMs,   &config_.stabilityLow,      &config_.stabilityHigh};
    const float defaults[] = {
        d.highPassHz,       d.floorWindowS,      d.floorQuantile,       d.floorFreezeMaxS, d.snrLowDb,
        d.snrHighDb,        d.detrendMs,         d.periodTauMs,         d.lagMinMs,        d.lagMaxMs,
        d.periodLow,        d.periodHigh,        d.crestWindowMs,       d.crestTauMs,      d.crestLowDb,
        d.crestHighDb,      d.shapeLow,          d.shapeHigh,           d.shapeTauMs,      d.scoreOn,
        d.scoreOff,         d.onDelayMs,         d.offDelayMs,          d.silenceDbfs,     d.faultTimeoutMs,
        d.faultRecoverMs,   d.decayWindowMs,     d.decayLowDb,          d.decayHighDb,     d.decaySmoothMs,
        d.periodDecayLowDb, d.periodDecayHighDb, d.periodDecaySmoothMs, d.confirmMs,       d.earlyOffMs,
        d.earlyOffScore,    d.stabilityTauMs,    d.stabilityLow,        d.stabilityHigh};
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
    floor_.setWindow(
        configureTimes(DetectorTimes::of(config_), DetectorTimes::of(d), config_.floorDecimation, kFloorCapacity));
    freezeMaxHops_ = timing_.hops(config_.floorFreezeMaxS * 1000.0f, 0);

    const float detrendAlpha = alphaFor(config_.detrendMs, hopMs);
    const float corrAlpha = alphaFor(config_.periodTauMs, hopMs);
    const int lagMin = clampCount(timing_.hops(config_.lagMinMs), 2, kMaxLagHops - 2, valid_);
    const int lagMax = clampCount(timing_.hops(config_.lagMaxMs), lagMin, kMaxLagHops - 2, valid_);
    // The band in fractional hops (the config's edges when in range, else the clamped lags).
    const bool lagsInRange = lagMin == timing_.hops(config_.lagMinMs) && lagMax == timing_.hops(config_.lagMaxMs);
    const float lagMinHops = lagsInRange ? config_.lagMinMs / hopMs : static_cast<float>(lagMin);
    const float lagMaxHops = lagsInRange ? config_.lagMaxMs / hopMs : static_cast<float>(lagMax);
    mainBand_.configure(detrendAlpha, corrAlpha, lagMinHops, lagMaxHops, config_.rejectShortPeriods);
    tiltedPeriod_.configure(detrendAlpha, corrAlpha, lagMinHops, lagMaxHops, config_.rejectShortPeriods);
    tiltedFrame_.setWindow(timing_.frameHops);

    crest_.setWindow(clampCount(timing_.hops(config_.crestWindowMs), 1, crest_.capacity(), valid_));
    crestAlpha_ = alphaFor(config_.crestTauMs, hopMs);
    shapeAlpha_ = alphaFor(config_.shapeTauMs, hopMs);
    confirmHops_ = config_.confirmMs > 0.0f ? timing_.hops(config_.confirmMs) : 0;
    earlyOffHops_ = timing_.hops(config_.earlyOffMs);
    stabilityTest_ = config_.stabilityTauMs > 0.0f;
    stabilityAlpha_ = alphaFor(config_.stabilityTauMs, hopMs);
    decayTest_ = config_.decayWindowMs > 0.0f;
    decayAlpha_ = alphaFor(config_.decaySmoothMs, hopMs);
    periodDecayAlpha_ = alphaFor(config_.periodDecaySmoothMs, hopMs);
    hopEnergy_.setWindow(hopEnergy_.capacity());
    if (decayTest_) {
        levelHistory_.setWindow(clampCount(timing_.hops(config_.decayWindowMs), 1, levelHistory_.capacity(), valid_));
    }
    reset();
}

void RobustDetector::reset() {
    resetStream();
    floor_.clear();
    floorPhase_ = 0;
    frozenHops_ = 0;
    mainBand_.reset();
    tiltedPeriod_.reset();
    tiltedFrame_.clear();
    crest_.clear();
    crestDbSmooth_ = 0.0f;
    shapeSmooth_ = 0.0f;
    levelHistory_.clear();
    smoothPower_ = 0.0f;
    hopEnergy_.clear();
    periodDecayDb_ = 0.0f;
    cachedFloorDb_ = 0.0f;
    floorPower_ = 1.0f;
    lowRun_ = 0;
    onAge_ = 0;
    lastPeriod_ = 0;
    rateStability_ = 0.0f;
}

void RobustDetector::onEveryHop(const HighPassHopEnergy::Hop& hop, bool fault) {
    // The tilted band's frame holds the same hops as the main band's: a fault hop empties it.
    if (fault) {
        tiltedFrame_.clear();
    } else {
        tiltedFrame_.push(hop.energyTilted);
    }
}

void RobustDetector::analyseFrame(float framePower, const HighPassHopEnergy::Hop& hop) {
    // --- Periodicity: detrended RMS envelope, exponentially weighted autocorrelation.
    const float env = std::sqrt(framePower);
    EnvelopePeriodicity::Cue cue = mainBand_.update(env);
    if (config_.tiltedBand) {
        // The tilted band's own envelope: speech and machines weigh less there and the blows'
        // clicks more. The more prominent of the two periods wins.
        float energy = 0.0f;
        for (int i = 0; i < tiltedFrame_.size(); ++i) {
            energy += tiltedFrame_.slot(i);
        }
        const float power = energy / static_cast<float>(tiltedFrame_.size() * timing_.hopSamples);
        const EnvelopePeriodicity::Cue tilted = tiltedPeriod_.update(std::sqrt(power));
        if (tilted.periodicity > cue.periodicity) {
            cue = tilted;
        }
    }
    const float periodicity = cue.periodicity;
    const float shape = cue.shape;
    const int period = cue.periodHops;

    // A blow train keeps its rate: the chosen period stays within a hop from hop to hop. An
    // aliased comb of peaks (an engine firing above the band) makes it jump between multiples.
    const bool steadyPeriod =
        period != 0 && lastPeriod_ != 0 && (period - lastPeriod_ <= 1 && lastPeriod_ - period <= 1);
    lastPeriod_ = period;
    rateStability_ += stabilityAlpha_ * ((steadyPeriod ? 1.0f : 0.0f) - rateStability_);

    // --- Impulsiveness: crest of the 1 ms envelope (max / mean sub-block power) over a window.
    crest_.push(CrestEntry{hop.energy, hop.peakSub});
    const int crestCount = crest_.size();
    float peak = 0.0f;
    float energy = 0.0f;
    for (int i = 0; i < crestCount; ++i) {  // storage order: a fixed float summation order
        const CrestEntry& h = crest_.slot(i);
        peak = h.peakSub > peak ? h.peakSub : peak;
        energy += h.energy;
    }
    float crestDb = 0.0f;
    if (energy > kTinyPower) {
        float peakPower = peak / static_cast<float>(front_.subSamples);
        float meanPower = energy / static_cast<float>(crestCount * timing_.hopSamples);
        if (config_.crestAboveFloor && floor_.size() > 0) {
            // The crest of what stands above the site noise: the blows' own impulsiveness,
            // which a steady background would otherwise dilute at low SNR.
            const float floorNow = floor_.quantile(config_.floorQuantile);
            if (floorNow != cachedFloorDb_) {
                cachedFloorDb_ = floorNow;
                floorPower_ = std::pow(10.0f, 0.1f * floorNow);
            }
            const float minExcess = kCrestMinExcess * floorPower_;
            if (meanPower - floorPower_ > minExcess) {
                peakPower -= floorPower_;
                meanPower -= floorPower_;
            }
        }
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

    // --- Steadiness: a blow train keeps its level; a slam's reverberation decays from its peak.
    float decayDb = 0.0f;
    if (decayTest_) {
        // The level of a one-pole average of the hop power: smoother than the crest window's
        // level at slow blow rates, and still falling at a reverberation's rate.
        smoothPower_ += decayAlpha_ * (hop.energy / static_cast<float>(timing_.hopSamples) - smoothPower_);
        // Measured on the power above the floor: a slam well inside the site noise decays
        // faster there than in the total level. Peak and level stay linear (one log a hop).
        if (floorDb != cachedFloorDb_) {
            cachedFloorDb_ = floorDb;
            floorPower_ = std::pow(10.0f, 0.1f * floorDb);
        }
        const float minExcess = 0.01f * floorPower_ + kTinyPower;
        const float excess = smoothPower_ - floorPower_ > minExcess ? smoothPower_ - floorPower_ : minExcess;
        levelHistory_.push(excess);
        float peakExcess = excess;
        for (int i = 0; i < levelHistory_.size(); ++i) {
            peakExcess = levelHistory_.slot(i) > peakExcess ? levelHistory_.slot(i) : peakExcess;
        }
        decayDb = 10.0f * std::log10(peakExcess / excess);
        // ... and per period: the energy above the floor of the last period against the one
        // before (each holds one blow, so a blow train's level jitter stays small). A flutter
        // echo loses 2-6 dB a period from its first reflection on.
        hopEnergy_.push(hop.energy);
        float perPeriodDb = 0.0f;
        if (period > 0 && hopEnergy_.size() >= 2 * period) {
            float now = 0.0f;
            float before = 0.0f;
            for (int i = 0; i < period; ++i) {
                now += hopEnergy_.fromNewest(i);
                before += hopEnergy_.fromNewest(i + period);
            }
            const float floorEnergy = floorPower_ * static_cast<float>(period * timing_.hopSamples);
            const float minEnergy = 0.01f * floorEnergy + kTinyPower;
            const float a = before - floorEnergy > minEnergy ? before - floorEnergy : minEnergy;
            const float b = now - floorEnergy > minEnergy ? now - floorEnergy : minEnergy;
            perPeriodDb = 10.0f * std::log10(a / b);
        }
        periodDecayDb_ += periodDecayAlpha_ * (perPeriodDb - periodDecayDb_);
    }

    // --- Combined score: all cues must agree (fuzzy AND = min). The decay counts until an ON
    // state is confirmed: after that, a level drop (loud speech ending over the tool) must
    // not release it; the level cue itself still does when the tool stops.
    const bool confirmed = gate_.state() != 0 && onAge_ >= confirmHops_;
    const float sDecay = confirmed
                             ? 1.0f
                             : (1.0f - ramp(decayDb, config_.decayLowDb, config_.decayHighDb)) *
                                   (1.0f - ramp(periodDecayDb_, config_.periodDecayLowDb, config_.periodDecayHighDb));
    const float sLevel = ramp(snrDb, config_.snrLowDb, config_.snrHighDb) * sDecay;
    const float sPeriod = ramp(periodicity, config_.periodLow, config_.periodHigh);
    const float sCrest = ramp(crestDbSmooth_, config_.crestLowDb, config_.crestHighDb);
    shapeSmooth_ += shapeAlpha_ * (shape - shapeSmooth_);
    const float sShape = ramp(shapeSmooth_, config_.shapeLow, config_.shapeHigh);
    const float sImpulse = sCrest < sShape ? sCrest : sShape;
    const float sStable = stabilityTest_ ? ramp(rateStability_, config_.stabilityLow, config_.stabilityHigh) : 1.0f;
    float score = sLevel < sPeriod ? sLevel : sPeriod;
    score = sStable < score ? sStable : score;
    score = sImpulse < score ? sImpulse : score;
    if (silent) {
        score = 0.0f;
    }
    gate_.step(score >= config_.scoreOn, score < config_.scoreOff);
    // A young ON state (an onset whose cues have not held for confirmMs) releases after the
    // shorter earlyOffMs: a slam's brief burst of cues costs little time ON.
    lowRun_ = score < config_.earlyOffScore ? lowRun_ + 1 : 0;
    onAge_ = gate_.state() != 0 ? (onAge_ < confirmHops_ ? onAge_ + 1 : onAge_) : 0;
    if (gate_.state() != 0 && onAge_ < confirmHops_ && lowRun_ >= earlyOffHops_) {
        gate_.force(0);
        onAge_ = 0;
    }

    last_.snrDb = snrDb;
    last_.periodicity = periodicity;
    last_.impulsiveness = crestDbSmooth_;
    last_.score = score;
    last_.rms = env;
    last_.shape = shapeSmooth_;
    if (floorDb != cachedFloorDb_) {
        cachedFloorDb_ = floorDb;
        floorPower_ = std::pow(10.0f, 0.1f * floorDb);
    }
    last_.floorRms = std::sqrt(floorPower_);
}

}  // namespace earshot::audio
