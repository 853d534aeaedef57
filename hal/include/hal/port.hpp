// SPDX-License-Identifier: MIT
#pragma once
// Common base of the HAL ports: no data, no copies, and a protected NON-virtual destructor, so a
// port can never be deleted through its interface and no deleting destructor (operator delete,
// hence malloc) is pulled into an MCU link. See docs/sim.md and style.md section 10.

namespace hal {

class Port {
public:
    Port(const Port&) = delete;
    Port& operator=(const Port&) = delete;
    Port(Port&&) = delete;
    Port& operator=(Port&&) = delete;

protected:
    Port() = default;
    ~Port() = default;
};

}  // namespace hal
