// SPDX-License-Identifier: MIT
#pragma once
// Per-sample front end: high-pass, then hop and sub-block sums of squares.
#include "earshot/audio/biquad.hpp"

namespace earshot::audio {

/// Per-sample front end of RobustDetector: high-pass, then the squared output summed per hop
/// and per sub-block (kSubBlocks per hop, the last one takes the rest), and the largest sub-block.
struct HighPassHopEnergy {
    static constexpr int kSubBlocks = 4;  // fine envelope: 1 ms at 4 ms hops
    struct Hop {
        float energy;
        float peakSub;       ///< largest sub-block energy of the hop
        float energyTilted;  ///< the hop's sum of squares of the band's first difference
    };
    Biquad highPass;
    int subSamples = 16;
    float subSumSq = 0.0f;
    int subFill = 0;
    int subIndex = 0;
    float hopSumSq = 0.0f;
    float hopPeakSub = 0.0f;
    float hopSumSqTilted = 0.0f;
    float previous = 0.0f;

    void add(float x) {
        const float y = highPass.step(x);
        const float d = y - previous;  // first difference: +6 dB per octave across the band
        previous = y;
        subSumSq += y * y;
        hopSumSqTilted += d * d;
        if (++subFill == subSamples && subIndex < kSubBlocks - 1) {
            closeSubBlock();
        }
    }
    void completeHop() { closeSubBlock(); }
    /// Ends the hop. A fault hop also restarts the filter (a NaN may have entered its state),
    /// and drops its open sub-block: when missing samples end a hop, the samples before the gap
    /// belong to that hop, not to the next one's first sub-block.
    Hop takeHop(bool fault) {
        const Hop h{hopSumSq, hopPeakSub, hopSumSqTilted};
        hopSumSq = 0.0f;
        hopSumSqTilted = 0.0f;
        hopPeakSub = 0.0f;
        subIndex = 0;
        if (fault) {
            highPass.clearState();
            previous = 0.0f;
            subSumSq = 0.0f;
            subFill = 0;
        }
        return h;
    }
    void reset() {
        highPass.clearState();
        previous = 0.0f;
        hopSumSqTilted = 0.0f;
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

}  // namespace earshot::audio
