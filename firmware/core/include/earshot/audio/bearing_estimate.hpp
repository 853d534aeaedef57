// SPDX-License-Identifier: MIT
#pragma once
// What the bearing estimator reports.
#include <cstdint>

namespace earshot::audio {

struct BearingEstimate {
    /// Direction from the array to the source, robot frame, atan2 convention: 0 = +x (forward),
    /// counter-clockwise positive, in [-pi, pi).
    float bearingRad = 0.0f;
    /// 0..1: the steered correlation peak over the sidelobe level, times the agreement between
    /// pairs, times the share of the averaging window filled with valid frames. 0 when invalid.
    float confidence = 0.0f;
    /// A linear array (two microphones, or all on one line) cannot tell a source from its mirror
    /// image about the array axis: both bearings fit equally, and this is true.
    bool ambiguous = false;
    /// The mirror of bearingRad about the array axis when ambiguous (bearingRad is then the one
    /// counter-clockwise of the axis from mic 0 to the farthest mic); else equal to bearingRad.
    float mirrorBearingRad = 0.0f;
    /// An estimate exists: at least one frame analysed since reset and not yet forgotten.
    bool valid = false;
    std::uint32_t updates = 0;  ///< estimates made since reset
};

}  // namespace earshot::audio
