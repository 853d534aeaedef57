// SPDX-License-Identifier: MIT
#include "hal_host/clocks.hpp"

#include <chrono>

namespace hal::host {

std::uint64_t WallClock::nowUs() const {
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(now).count());
}

}  // namespace hal::host
