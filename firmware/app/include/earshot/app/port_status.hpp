// SPDX-License-Identifier: MIT
#pragma once
// The verdict on a sampling port's read status, shared by the stages that read one (odometry,
// the external command): Ok and Overrun returned data; every other status is counted in the
// stage's fault counters and means nothing usable this tick.
#include "earshot/math/saturate.hpp"
#include "hal/status.hpp"

namespace earshot::app {

/// True when the read returned data (Ok, Overrun). Otherwise counts the status in `faults`
/// (fields stale, invalid, notReady, error) and returns false.
template <class Faults>
[[nodiscard]] bool readReturnedData(hal::Status status, Faults& faults) {
    switch (status) {
        case hal::Status::Ok:
        case hal::Status::Overrun: return true;
        case hal::Status::Stale: math::saturatingAdd(faults.stale); return false;
        case hal::Status::Invalid: math::saturatingAdd(faults.invalid); return false;
        case hal::Status::NotReady: math::saturatingAdd(faults.notReady); return false;
        case hal::Status::Error: math::saturatingAdd(faults.error); return false;
    }
    return false;
}

}  // namespace earshot::app
