// SPDX-License-Identifier: MIT
#pragma once
// The audio risk one tick hands the control loop: z and whether the audio path is faulted.
#include <cstdint>

namespace earshot::app {

struct RiskSample {
    float z = 0.0f;        ///< jackhammer risk in [0, 1]
    bool faulted = false;  ///< audio stalled or the detector's fail-safe on (AudioRisk::faulted)
};

/// Counted risk faults (saturating).
struct RiskFaults {
    std::uint32_t audioFault = 0;   ///< ticks with the audio path faulted: z = 1 (full margin)
    std::uint32_t riskInvalid = 0;  ///< z NaN or outside [0, 1]: z = 1 (full margin)
};

/// The risk the filter may enforce: z itself, or 1 (assume the hazard) when the audio path is
/// faulted or z is not a number in [0, 1]; each case is counted.
[[nodiscard]] float enforceableRisk(const RiskSample& sample, RiskFaults& faults);

}  // namespace earshot::app
