// SPDX-License-Identifier: MIT
#pragma once
// Semihosting console: LineBuffer formatting, sent to the host with SYS_WRITE0.
#include "board/semihost_c.h"
#include "earshot/testbed/line_buffer.hpp"

namespace earshot::mps2 {

class Line : public testbed::LineBuffer {
public:
    /// Sends the line (with a newline) to the host console and clears it.
    void flush() {
        earshot_semihost_write0(terminated());
        clear();
    }
};

}  // namespace earshot::mps2
