// SPDX-License-Identifier: MIT
#pragma once
// The streaming interface of the jackhammer detectors (docs/audio.md). Feed PCM frames of any
// length (float in [-1, 1] or int16) at a fixed rate of 8-48 kHz; each completed hop calls
// sink(const HopReport&). No heap: every buffer is sized at compile time (limits.hpp).
//
//   PaperDetector  - the paper's detector exactly as printed (kept to reproduce the paper).
//   RobustDetector - the product default; fixes the paper detector's weaknesses.
//   EnergyDetector - a plain energy threshold with hysteresis (evaluation baseline only).
//
// Fail-safe (all three): a hop that contains a NaN/Inf (or beyond +-64) sample or samples that
// never arrived (noteMissing) is a fault hop: it is counted (faultCount) and flagged in its
// report, and it is left out of the analysis. Once faults have lasted faultTimeoutMs without a
// break, the output is forced ON (the safety filter assumes risk) and stays ON until valid audio
// has flowed for faultRecoverMs without a fault.
//
// Structure: HopDetector<Derived, Front> (process, noteMissing) runs a per-sample front end
// (HopEnergy, HighPassHopEnergy) and hands each completed hop to HopFramer (fault hops,
// fail-safe, frames of hops, the report); a detector adds only its analysis of a frame
// (analyseFrame).
#include <cstdint>

#include "earshot/audio/hop_framer.hpp"
#include "earshot/audio/hop_report.hpp"
#include "earshot/audio/limits.hpp"

namespace earshot::audio {

namespace detail {
[[nodiscard]] inline float toFloat(float x) { return x; }
[[nodiscard]] inline float toFloat(std::int16_t x) { return static_cast<float>(x) * kInt16Scale; }
}  // namespace detail

/// The streaming interface of the detectors (CRTP): process() for float and int16 frames of any
/// length, noteMissing(). Front is the per-sample front end (see HopEnergy); Derived supplies
/// analyseFrame(framePower, const Front::Hop&), called for every frame of frameHops valid hops
/// (framePower = its mean power), which updates last_ and steps gate_. Derived may also have
/// onEveryHop(const Front::Hop&, bool fault), called for every hop, faults included.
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
    /// The time base of a detector config (its sampleRateHz, hopMs and frameMs).
    template <class Config>
    explicit HopDetector(const Config& config) : HopFramer(config.sampleRateHz, config.hopMs, config.frameMs) {}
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
        if constexpr (requires(Derived & d) { d.onEveryHop(hop, status.fault); }) {
            static_cast<Derived*>(this)->onEveryHop(hop, status.fault);  // before the frame's analysis
        }
        if (status.frameReady) {
            static_cast<Derived*>(this)->analyseFrame(status.framePower, hop);
        }
        return report(status.fault);
    }
};

}  // namespace earshot::audio
