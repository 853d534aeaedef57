// SPDX-License-Identifier: MIT
#pragma once
// Streaming jackhammer detectors (docs/audio.md). Feed PCM frames of any length (float in
// [-1, 1] or int16) at a fixed rate of 8-48 kHz; each completed hop calls sink(const HopReport&).
// No heap: every buffer is sized at compile time for 48 kHz and the largest window.
//
//   PaperDetector  - the paper's detector exactly as printed (kept to reproduce the paper).
//   RobustDetector - the product default; fixes the paper detector's weaknesses.
//   EnergyDetector - a plain energy threshold with hysteresis (evaluation baseline only).
//
// Fail-safe (all three): a hop that contains a NaN/Inf (or beyond +-64) sample or samples that never arrived
// (noteMissing) is a fault hop: it is counted (faultCount) and flagged in its report, and it is
// left out of the analysis. Once faults have lasted faultTimeoutMs without a break, the output
// is forced ON (the safety filter assumes risk) and stays ON until valid audio has flowed for
// faultRecoverMs without a fault.
//
// Structure: the streaming plumbing is shared. HopDetector<Derived, Front> (process, noteMissing)
// runs a per-sample front end (HopEnergy, HighPassHopEnergy) and hands each completed hop to
// HopFramer (fault hops, fail-safe, frames of hops, the report); a detector adds only its
// analysis of a frame (analyseFrame).
#include <cstdint>

#include "earshot/audio/features.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

inline constexpr int kMinSampleRateHz = 8000;
inline constexpr int kMaxSampleRateHz = 48000;
inline constexpr int kMaxHopSamples = 480;  ///< 10 ms at 48 kHz
inline constexpr int kMaxFrameHops = 16;    ///< a frame is 1..16 hops long
inline constexpr int kMaxFloorValues = 2048;
inline constexpr int kMaxPeriodFrames = 512;
inline constexpr int kMaxLagHops = 64;
inline constexpr float kInt16Scale = 1.0f / 32768.0f;
/// Samples beyond +-64 full scale are not audio (and their squares could overflow the sums):
/// they are treated like NaN (a fault hop).
inline constexpr float kMaxAbsSample = 64.0f;

struct HopReport {              // emitted once per hop
    std::uint64_t endSample;    ///< samples consumed (incl. missing ones) since reset(), at hop end
    std::uint8_t state;         ///< z in {0, 1} (after the fail-safe)
    float snrDb;                ///< level cue; unit documented per detector (see docs/audio.md)
    float periodicity;          ///< periodicity cue
    float impulsiveness;        ///< impulsiveness cue (0 for PaperDetector)
    float score;                ///< combined score in [0, 1] (0 for detectors without one)
    std::uint8_t fault;         ///< 1: this hop saw invalid or missing input; 2: fail-safe active
    float rms;                  ///< current frame RMS (linear full scale; HP-filtered for Robust)
    float floorRms;             ///< noise-floor RMS the SNR is taken against
    float shape;                ///< Robust: envelope pulse shape (rho(T) + rho(T/2)) / 2, smoothed; else 0
};

/// Configuration of PaperDetector (and the time base shared by all detectors). Out-of-range
/// values are clamped to the nearest supported value and valid() reports false.
struct DetectorConfig {
    int sampleRateHz = 16000;    ///< 8000..48000
    float frameMs = 16.0f;       ///< N = 256 samples at 16 kHz; whole number of hops (rounded)
    float hopMs = 4.0f;          ///< 64 samples at 16 kHz (rounded to whole samples)
    float floorWindowS = 3.0f;   ///< M: median over the last M frame RMS values
    float periodWindowS = 1.0f;  ///< K: autocorrelation window of frame RMS values
    float lagMinMs = 28.0f;      ///< lag band of f_peak = max rho(tau): 10-35.7 Hz
    float lagMaxMs = 100.0f;
    float snrOnDb = 2.0f;        ///< mu_on  (SNR_dB = 10 log10 of an RMS ratio, as printed)
    float snrOffDb = -1.0f;      ///< mu_off
    float periodOn = 0.22f;      ///< gamma_on
    float periodOff = 0.12f;     ///< gamma_off
    float onDelayMs = 180.0f;
    float offDelayMs = 400.0f;
    float faultTimeoutMs = 100.0f;   ///< continuous fault time before the fail-safe forces ON
    float faultRecoverMs = 1000.0f;  ///< fault-free time before the fail-safe lets go
};

/// Tracks fault hops and the fail-safe latch; shared by the detectors.
class FailSafe {
public:
    void configure(int timeoutHops, int recoverHops) {
        timeoutHops_ = timeoutHops < 1 ? 1 : timeoutHops;
        recoverHops_ = recoverHops < 1 ? 1 : recoverHops;
        reset();
    }
    void reset() {
        faultRun_ = 0;
        cleanRun_ = 0;
        active_ = false;
        faults_ = 0;
    }
    /// One hop; returns true while the fail-safe forces the output ON.
    bool step(bool faultHop) {
        if (faultHop) {
            ++faults_;
            cleanRun_ = 0;
            if (faultRun_ < timeoutHops_) {
                ++faultRun_;
            }
            if (faultRun_ >= timeoutHops_) {
                active_ = true;
            }
        } else {
            faultRun_ = 0;
            if (active_ && ++cleanRun_ >= recoverHops_) {
                active_ = false;
                cleanRun_ = 0;
            }
        }
        return active_;
    }
    [[nodiscard]] bool active() const { return active_; }
    [[nodiscard]] std::uint32_t faults() const { return faults_; }

private:
    int timeoutHops_ = 1;
    int recoverHops_ = 1;
    int faultRun_ = 0;
    int cleanRun_ = 0;
    bool active_ = false;
    std::uint32_t faults_ = 0;
};

/// Time base derived from a config: hop and frame lengths in samples, durations in hops.
struct HopTiming {
    int sampleRateHz = 16000;
    int hopSamples = 64;
    int frameHops = 4;
    bool valid = true;
    /// Hops closest to a duration (at least minHops).
    [[nodiscard]] int hops(float ms, int minHops = 1) const;
    static HopTiming make(int sampleRateHz, float hopMs, float frameMs);
};

namespace detail {
[[nodiscard]] inline float toFloat(float x) { return x; }
[[nodiscard]] inline float toFloat(std::int16_t x) { return static_cast<float>(x) * kInt16Scale; }
// Config checks of the Paper and Robust constructors; both clear valid when they replace a value.
// Inline: out of line they cost the Robust constructor (the firmware's deepest stack path) 16 B.
/// A finite value, else the fallback.
[[nodiscard]] inline float finiteOr(float value, float fallback, bool& valid) {
    if (math::isFinite(value)) {
        return value;
    }
    valid = false;
    return fallback;
}
/// n clamped to [lo, hi].
[[nodiscard]] inline int clampCount(int n, int lo, int hi, bool& valid) {
    if (n < lo || n > hi) {
        valid = false;
        return n < lo ? lo : hi;
    }
    return n;
}
}  // namespace detail

/// Per-sample front end of PaperDetector and EnergyDetector: the hop's sum of squares.
/// A front end holds only what the per-sample loop touches (HopDetector keeps it in registers):
/// add(x) per sample, completeHop() after the hop's last sample, takeHop(fault) -> Hop (energy
/// first) once per hop, reset().
struct HopEnergy {
    struct Hop {
        float energy;
    };
    float sumSq = 0.0f;

    void add(float x) { sumSq += x * x; }
    /// The hop's last sample has been added (not called when missing samples end the hop).
    void completeHop() {}
    /// The hop's sums, and a fresh start for the next hop.
    Hop takeHop(bool /*fault*/) {
        const Hop h{sumSq};
        sumSq = 0.0f;
        return h;
    }
    void reset() { sumSq = 0.0f; }
};

/// Per-sample front end of RobustDetector: high-pass, then the squared output summed per hop
/// and per sub-block (kSubBlocks per hop, the last one takes the rest), and the largest sub-block.
struct HighPassHopEnergy {
    static constexpr int kSubBlocks = 4;  // fine envelope: 1 ms at 4 ms hops
    struct Hop {
        float energy;
        float peakSub;  ///< largest sub-block energy of the hop
    };
    Biquad highPass;
    int subSamples = 16;
    float subSumSq = 0.0f;
    int subFill = 0;
    int subIndex = 0;
    float hopSumSq = 0.0f;
    float hopPeakSub = 0.0f;

    void add(float x) {
        const float y = highPass.step(x);
        subSumSq += y * y;
        if (++subFill == subSamples && subIndex < kSubBlocks - 1) {
            closeSubBlock();
        }
    }
    void completeHop() { closeSubBlock(); }
    /// A fault hop restarts the filter (a NaN may have entered its state). The open sub-block is
    /// not touched: when missing samples end a hop, the samples before the gap in its open
    /// sub-block carry into the next hop's first sub-block (the existing behaviour, kept bit-exact).
    Hop takeHop(bool fault) {
        const Hop h{hopSumSq, hopPeakSub};
        hopSumSq = 0.0f;
        hopPeakSub = 0.0f;
        subIndex = 0;
        if (fault) {
            highPass.clearState();
        }
        return h;
    }
    void reset() {
        highPass.clearState();
        subSumSq = 0.0f;
        subFill = 0;
        subIndex = 0;
        hopSumSq = 0.0f;
        hopPeakSub = 0.0f;
    }

private:
    // Always inlined: run() keeps a copy of the front end in registers, and an out-of-line call
    // on it (at -Os) would push the filter state through memory on every sample.
    [[gnu::always_inline]] void closeSubBlock() {
        hopSumSq += subSumSq;
        if (subSumSq > hopPeakSub) {
            hopPeakSub = subSumSq;
        }
        ++subIndex;
        subSumSq = 0.0f;
        subFill = 0;
    }
};

/// What every detector does around its analysis, once per hop: counts samples, flags fault
/// hops, steps the fail-safe, keeps the last frameHops hop energies (a frame = the last frameHops
/// valid hops) and builds the report. Not a template, so this code exists once in the firmware.
class HopFramer {
public:
    [[nodiscard]] int hopSamples() const { return timing_.hopSamples; }
    [[nodiscard]] int sampleRateHz() const { return timing_.sampleRateHz; }
    [[nodiscard]] std::uint8_t state() const { return state_; }
    [[nodiscard]] bool valid() const { return valid_; }
    [[nodiscard]] std::uint32_t faultCount() const { return failSafe_.faults(); }

protected:
    struct HopStatus {
        bool fault;         ///< the hop saw invalid or missing input
        bool frameReady;    ///< a frame of frameHops valid hops ends with this hop
        float framePower;   ///< its mean power (when frameReady)
    };
    HopFramer(int sampleRateHz, float hopMs, float frameMs)
        : timing_(HopTiming::make(sampleRateHz, hopMs, frameMs)), valid_(timing_.valid) {}
    /// Ends the hop whose sum of squares is hopEnergy (the fail-safe steps before the analysis).
    HopStatus endHop(float hopEnergy);
    /// The report of the hop just ended: the last cues, the gate's state unless the fail-safe
    /// forces ON.
    HopReport report(bool fault);
    void resetFraming();

    // Widest members first, the flags last: no padding inside (the firmware's RAM is tight).
    std::uint64_t samples_ = 0;
    HopReport last_{};  ///< cues of the last analysed frame (held through fault hops)
    std::array<float, kMaxFrameHops> hopEnergy_{};  // last frameHops hop energies
    HopTiming timing_;
    int hopFill_ = 0;  // samples of the hop being filled
    int hopEnergyHead_ = 0;
    int hopsSinceInvalid_ = 0;  // valid hops since the last fault hop (frames need frameHops)
    DelayedHysteresis gate_;
    FailSafe failSafe_;
    bool valid_ = true;
    bool hopInvalid_ = false;  // the hop being filled saw invalid or missing input
    std::uint8_t state_ = 0;
};

/// The streaming interface of the detectors (CRTP): process() for float and int16 frames of any
/// length, noteMissing(). Front is the per-sample front end (see HopEnergy); Derived supplies
/// analyseFrame(framePower, const Front::Hop&), called for every frame of frameHops valid hops
/// (framePower = its mean power), which updates last_ and steps gate_.
template <class Derived, class Front>
class HopDetector : public HopFramer {
public:
    template <class Sink>
    void process(const float* samples, int count, Sink&& sink) {
        run(samples, count, sink);
    }
    template <class Sink>
    void process(const std::int16_t* samples, int count, Sink&& sink) {
        run(samples, count, sink);
    }
    /// Samples that never arrived: time advances, the hops they fall in are fault hops.
    template <class Sink>
    void noteMissing(int samples, Sink&& sink) {
        int left = samples;
        while (left > 0) {
            const int take = left < timing_.hopSamples - hopFill_ ? left : timing_.hopSamples - hopFill_;
            hopFill_ += take;
            left -= take;
            hopInvalid_ = true;
            if (hopFill_ == timing_.hopSamples) {
                sink(finishHop());
            }
        }
    }

protected:
    HopDetector(int sampleRateHz, float hopMs, float frameMs) : HopFramer(sampleRateHz, hopMs, frameMs) {}
    void resetStream() {
        front_.reset();
        resetFraming();
    }

    Front front_;

private:
    template <class T, class Sink>
    void run(const T* samples, int count, Sink& sink) {
        if (samples == nullptr) {
            return;
        }
        // Hot loop on locals (the sink call would otherwise force the members through memory).
        Front front = front_;
        int fill = hopFill_;
        bool invalid = hopInvalid_;
        const int hop = timing_.hopSamples;
        for (int i = 0; i < count; ++i) {
            float x = detail::toFloat(samples[i]);
            if (!(x <= kMaxAbsSample && x >= -kMaxAbsSample)) {  // NaN, Inf or absurd
                invalid = true;
                x = 0.0f;
            }
            front.add(x);
            if (++fill == hop) {
                front.completeHop();
                front_ = front;
                hopFill_ = fill;
                hopInvalid_ = invalid;
                sink(finishHop());
                front = front_;  // finishHop may restart the filter
                fill = hopFill_;
                invalid = hopInvalid_;
            }
        }
        front_ = front;
        hopFill_ = fill;
        hopInvalid_ = invalid;
    }
    HopReport finishHop() {
        const typename Front::Hop hop = front_.takeHop(hopInvalid_);
        const HopStatus status = endHop(hop.energy);
        if (status.frameReady) {
            static_cast<Derived*>(this)->analyseFrame(status.framePower, hop);
        }
        return report(status.fault);
    }
};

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
    [[nodiscard]] int lagMinHops() const { return lagMin_; }
    [[nodiscard]] int lagMaxHops() const { return lagMax_; }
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

/// Configuration of RobustDetector. Cue definitions: docs/audio.md.
struct RobustConfig {
    int sampleRateHz = 16000;
    float frameMs = 8.0f;          ///< envelope frame (2 hops): keeps 33 Hz blows sharp
    float hopMs = 4.0f;            ///< 250 Hz envelope rate (Nyquist 125 Hz: no aliasing of 15-45 Hz)
    float highPassHz = 700.0f;     ///< pre-filter: blows are broadband, engines and rumble are not
    // Level cue: power dB of the high-passed frame over a low-percentile floor.
    float floorWindowS = 6.0f;
    float floorQuantile = 0.2f;
    int floorDecimation = 4;       ///< floor takes every n-th hop's level
    float floorFreezeMaxS = 10.0f; ///< floor frozen while ON, for at most this long
    float snrLowDb = 0.5f;         ///< level score ramps from 0 at snrLowDb ...
    float snrHighDb = 2.5f;        ///< ... to 1 at snrHighDb (power dB)
    // Periodicity cue: detrended envelope, exponentially weighted autocorrelation, peak prominence.
    float detrendMs = 40.0f;
    float periodTauMs = 200.0f;
    float lagMinMs = 28.0f;        ///< 35.7 Hz
    float lagMaxMs = 72.0f;        ///< 13.9 Hz
    float periodLow = 0.20f;
    float periodHigh = 0.45f;
    // Impulsiveness cue: crest of the 1 ms envelope over a window, smoothed.
    float crestWindowMs = 64.0f;
    float crestTauMs = 60.0f;
    float crestLowDb = 3.9f;
    float crestHighDb = 4.7f;
    // ... and a pulse-shaped envelope period: (rho(T) + rho(T/2)) / 2 is 0 for a sinusoidal
    // (engine) modulation and positive for a train of short blows.
    float shapeLow = 0.01f;
    float shapeHigh = 0.05f;
    float shapeTauMs = 100.0f;     ///< one-pole smoothing of the shape (the chosen peak can jump)
    // Decision on the combined score (min of the three cue scores).
    float scoreOn = 0.5f;
    float scoreOff = 0.2f;
    float onDelayMs = 60.0f;
    float offDelayMs = 200.0f;
    float silenceDbfs = -90.0f;    ///< below this frame level the input is digital silence (score 0)
    float faultTimeoutMs = 100.0f;
    float faultRecoverMs = 500.0f;
};

class RobustDetector : public HopDetector<RobustDetector, HighPassHopEnergy> {
public:
    explicit RobustDetector(const RobustConfig& config = {});

    [[nodiscard]] const RobustConfig& config() const { return config_; }
    void reset();

private:
    friend class HopDetector<RobustDetector, HighPassHopEnergy>;
    void analyseFrame(float framePower, const HighPassHopEnergy::Hop& hop);

    RobustConfig config_;
    // Level.
    SlidingQuantile<1024> floor_;
    int floorPhase_ = 0;
    int frozenHops_ = 0;
    int freezeMaxHops_ = 0;
    // Periodicity.
    float detrendAlpha_ = 0.1f;
    float envMean_ = 0.0f;
    bool envMeanInit_ = false;
    float corrAlpha_ = 0.01f;
    std::array<float, kMaxLagHops + 1> history_{};  // detrended envelope, newest at historyHead_
    int historyHead_ = 0;
    int historyCount_ = 0;
    std::array<float, kMaxLagHops + 1> corr_{};  // exponentially weighted sum d_t d_{t-tau}
    int lagMin_ = 7;
    int lagMax_ = 18;
    // Impulsiveness.
    std::array<float, 64> crestPeak_{};    // per-hop max sub-block energy
    std::array<float, 64> crestEnergy_{};  // per-hop energy
    int crestHops_ = 16;
    int crestHead_ = 0;
    int crestCount_ = 0;
    float crestAlpha_ = 0.03f;
    float crestDbSmooth_ = 0.0f;
    float shapeAlpha_ = 0.04f;
    float shapeSmooth_ = 0.0f;
};

/// Baseline: power-dB level over a 3 s median floor, ON >= onDb, OFF < offDb, with delays.
struct EnergyConfig {
    int sampleRateHz = 16000;
    float frameMs = 16.0f;
    float hopMs = 4.0f;
    float floorWindowS = 3.0f;
    float onDb = 3.0f;
    float offDb = 1.5f;
    float onDelayMs = 100.0f;
    float offDelayMs = 300.0f;
    float faultTimeoutMs = 100.0f;
    float faultRecoverMs = 500.0f;
};

class EnergyDetector : public HopDetector<EnergyDetector, HopEnergy> {
public:
    explicit EnergyDetector(const EnergyConfig& config = {});
    void reset();

private:
    friend class HopDetector<EnergyDetector, HopEnergy>;
    void analyseFrame(float framePower, const HopEnergy::Hop& hop);

    EnergyConfig config_;
    SlidingQuantile<kMaxFloorValues> floor_;
};

}  // namespace earshot::audio
