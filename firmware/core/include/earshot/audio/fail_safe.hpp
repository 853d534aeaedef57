// SPDX-License-Identifier: MIT
#pragma once
// The detectors' fail-safe latch on invalid or missing input.
#include <cstdint>

#include "earshot/audio/delayed_hysteresis.hpp"
#include "earshot/math/saturate.hpp"

namespace earshot::audio {

/// Counts fault hops and latches the output ON: ON after timeoutHops fault hops in a row, OFF
/// again after recoverHops clean hops in a row. The latch is a DelayedHysteresis whose
/// on-condition is a fault hop and whose off-condition is a clean one.
class FailSafe {
public:
    void configure(int timeoutHops, int recoverHops) {
        latch_.configure(timeoutHops, recoverHops);
        faults_ = 0;
    }
    void reset() {
        latch_.reset();
        faults_ = 0;
    }
    /// One hop; returns true while the fail-safe forces the output ON.
    bool step(bool faultHop) {
        if (faultHop) {
            math::saturatingAdd(faults_);
        }
        return latch_.step(faultHop, !faultHop) != 0;
    }
    [[nodiscard]] bool active() const { return latch_.state() != 0; }
    [[nodiscard]] std::uint32_t faults() const { return faults_; }

private:
    DelayedHysteresis latch_;
    std::uint32_t faults_ = 0;
};

}  // namespace earshot::audio
