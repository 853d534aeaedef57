// SPDX-License-Identifier: MIT
#pragma once
// What the consumer found, and the one place it is printed: report_host.cpp (stdout) on the
// host, mps2/report_semihost.cpp (semihosting, no printf: no heap) on the MCU.
#include <cstdint>

namespace consumer {

struct Summary {
    bool ok = false;
    const char* failure = "";  ///< what failed first (when !ok)
    float accelMps2 = 0.0f;    ///< the filtered command of the single step
    float omegaRadps = 0.0f;
    float slackM = 0.0f;         ///< its barrier row lgH2 . u - rhs (>= 0: the barrier condition holds)
    float nominalSlackM = 0.0f;  ///< the same row for the nominal command (< 0: the filter had to act)
    std::uint32_t ticks = 0;     ///< control-loop ticks until the goal was reached
    float minClearanceM = 0.0f;  ///< closest the loop's robot came to the obstacle's edge
};

void report(const Summary& summary);

}  // namespace consumer
