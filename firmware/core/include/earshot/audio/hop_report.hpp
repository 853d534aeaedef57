// SPDX-License-Identifier: MIT
#pragma once
// What a detector emits once per hop.
#include <cstdint>

namespace earshot::audio {

struct HopReport {            // emitted once per hop
    std::uint64_t endSample;  ///< samples consumed (incl. missing ones) since reset(), at hop end
    std::uint8_t state;       ///< z in {0, 1} (after the fail-safe)
    float snrDb;              ///< level cue; unit documented per detector (see docs/audio.md)
    float periodicity;        ///< periodicity cue
    float impulsiveness;      ///< impulsiveness cue (0 for PaperDetector)
    float score;              ///< combined score in [0, 1] (0 for detectors without one)
    std::uint8_t fault;       ///< 1: this hop saw invalid or missing input; 2: fail-safe active
    float rms;                ///< current frame RMS (linear full scale; HP-filtered for Robust)
    float floorRms;           ///< noise-floor RMS the SNR is taken against
    float shape;              ///< Robust: envelope pulse shape (rho(T) + rho(T/2)) / 2, smoothed; else 0
};

}  // namespace earshot::audio
