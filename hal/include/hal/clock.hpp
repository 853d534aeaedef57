// SPDX-License-Identifier: MIT
#pragma once
// Monotonic clock port.
#include <cstdint>

#include "hal/port.hpp"

namespace hal {

class Clock : public Port {
public:
    /// Microseconds since an arbitrary epoch; never decreases. Wraps after 584,000 years.
    [[nodiscard]] virtual std::uint64_t nowUs() const = 0;

protected:
    Clock() = default;
    ~Clock() = default;
};

}  // namespace hal
