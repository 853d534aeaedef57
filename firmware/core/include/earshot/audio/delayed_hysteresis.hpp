// SPDX-License-Identifier: MIT
#pragma once
// The detectors' on/off decision.
#include <cstdint>

namespace earshot::audio {

/// Two-threshold decision with on/off delays, counted in hops. While OFF, z turns ON at the end
/// of the onDelayHops-th consecutive hop whose on-condition holds; while ON, z turns OFF at the
/// end of the offDelayHops-th consecutive hop whose off-condition holds. Anything else holds z.
class DelayedHysteresis {
public:
    DelayedHysteresis() = default;
    DelayedHysteresis(int onDelayHops, int offDelayHops) { configure(onDelayHops, offDelayHops); }
    void configure(int onDelayHops, int offDelayHops) {
        onDelay_ = onDelayHops < 1 ? 1 : onDelayHops;
        offDelay_ = offDelayHops < 1 ? 1 : offDelayHops;
        reset();
    }
    void reset() {
        state_ = 0;
        run_ = 0;
    }
    /// One hop. Returns the state after it.
    std::uint8_t step(bool onCondition, bool offCondition) {
        const bool toward = state_ == 0 ? onCondition : offCondition;
        if (!toward) {
            run_ = 0;
            return state_;
        }
        ++run_;
        if (run_ >= (state_ == 0 ? onDelay_ : offDelay_)) {
            state_ = state_ == 0 ? 1 : 0;
            run_ = 0;
        }
        return state_;
    }
    /// Forces a state (used when the fail-safe hands control back).
    void force(std::uint8_t state) {
        state_ = state != 0 ? 1 : 0;
        run_ = 0;
    }
    [[nodiscard]] std::uint8_t state() const { return state_; }
    [[nodiscard]] int onDelayHops() const { return onDelay_; }
    [[nodiscard]] int offDelayHops() const { return offDelay_; }

private:
    int onDelay_ = 1;
    int offDelay_ = 1;
    int run_ = 0;
    std::uint8_t state_ = 0;
};

}  // namespace earshot::audio
