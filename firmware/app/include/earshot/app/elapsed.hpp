// SPDX-License-Identifier: MIT
#pragma once
// Microseconds between two clock readings, saturated to 32 bits; 0 if time went backwards.
#include <cstdint>

namespace earshot::app {

[[nodiscard]] inline std::uint32_t elapsedUs(std::uint64_t fromUs, std::uint64_t toUs) {
    if (toUs <= fromUs) {
        return 0u;
    }
    const std::uint64_t d = toUs - fromUs;
    return d > 0xffffffffull ? 0xffffffffu : static_cast<std::uint32_t>(d);
}

}  // namespace earshot::app
