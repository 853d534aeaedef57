// SPDX-License-Identifier: MIT
// Per-hop bookkeeping every detector shares: fault hops, fail-safe, frames, the report.
#include "earshot/audio/hop_framer.hpp"

namespace earshot::audio {

HopFramer::HopStatus HopFramer::endHop(float hopEnergy) {
    samples_ += static_cast<std::uint64_t>(hopFill_);
    hopFill_ = 0;
    HopStatus status{hopInvalid_, false, 0.0f};
    hopInvalid_ = false;
    failSafe_.step(status.fault);
    if (status.fault) {
        hopsSinceInvalid_ = 0;  // the next frameHops frames would contain the bad hop
    } else {
        hopEnergy_.push(hopEnergy);
        if (hopsSinceInvalid_ < timing_.frameHops) {
            ++hopsSinceInvalid_;
        }
    }
    if (!status.fault && hopsSinceInvalid_ >= timing_.frameHops) {
        // The ring is full here; summed in storage order (a fixed float summation order).
        float frameEnergy = 0.0f;
        for (int i = 0; i < timing_.frameHops; ++i) {
            frameEnergy += hopEnergy_.slot(i);
        }
        status.frameReady = true;
        status.framePower = frameEnergy / static_cast<float>(timing_.hopSamples * timing_.frameHops);
    }
    return status;
}

HopReport HopFramer::report(bool fault) {
    const bool failSafeOn = failSafe_.active();
    state_ = failSafeOn ? 1 : gate_.state();
    HopReport r = last_;
    r.endSample = samples_;
    r.state = state_;
    r.fault = failSafeOn ? 2 : (fault ? 1 : 0);
    return r;
}

void HopFramer::resetFraming() {
    hopFill_ = 0;
    hopInvalid_ = false;
    samples_ = 0;
    hopEnergy_.clear();
    hopsSinceInvalid_ = 0;
    gate_.reset();
    failSafe_.reset();
    state_ = 0;
    last_ = HopReport{};
}

}  // namespace earshot::audio
