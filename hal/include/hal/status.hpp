// SPDX-License-Identifier: MIT
#pragma once
// Result of every HAL port call. Recoverable conditions are values, never exceptions or asserts.
#include <cstdint>

namespace hal {

enum class Status : std::uint8_t {
    Ok,        ///< the call did what it says
    NotReady,  ///< nothing new yet (e.g. no odometry sample since the last read); try next tick
    Stale,     ///< data returned but older than its validity window
    Invalid,   ///< data returned but flagged invalid by the source (sensor fault)
    Overrun,   ///< the source lost data (buffer overrun); the call still returned what it had
    Error,     ///< the device failed; outputs untouched
};

}  // namespace hal
