// SPDX-License-Identifier: MIT
// Board bring-up check: FPU enabled (a float division and sqrt that need the FPU), semihosting
// console, stack paint, and the exit code (0 only if the float results are exact).
#include <cmath>
#include <cstdint>

#include "board/console.hpp"

namespace {
volatile float gNumerator = 2.0f;
}

int main() {
    const float root = std::sqrt(gNumerator * 8.0f);  // vsqrt.f32 with -fno-math-errno: exactly 4
    const float third = gNumerator / 6.0f;
    earshot::mps2::Line line;
    line.text("hello from mps2: sqrt(16)=")
        .fixed(root, 3)
        .text(" 2/6=")
        .bits(third)
        .text(" stack_reserved=")
        .u32(earshot_stack_reserved())
        .text(" stack_used=")
        .u32(earshot_stack_high_water());
    line.flush();
    // 1/3 in binary32 is 0x3eaaaaab.
    return (root == 4.0f && third == 1.0f / 3.0f) ? 0 : 1;
}
