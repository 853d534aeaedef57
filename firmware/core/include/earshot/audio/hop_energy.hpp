// SPDX-License-Identifier: MIT
#pragma once
// Per-sample front end: the sum of squares of each hop.

namespace earshot::audio {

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

}  // namespace earshot::audio
