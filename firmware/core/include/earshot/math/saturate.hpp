// SPDX-License-Identifier: MIT
#pragma once
// Saturating event counters: every fault and statistics counter of the core and the app stops at
// its maximum instead of wrapping, so a counter never reports fewer events than happened.
#include <cstdint>

namespace earshot::math {

/// counter += by, stopping at UINT32_MAX.
inline void saturatingAdd(std::uint32_t& counter, std::uint32_t by = 1u) {
    counter = counter > UINT32_MAX - by ? UINT32_MAX : counter + by;
}

}  // namespace earshot::math
