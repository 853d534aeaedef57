// SPDX-License-Identifier: MIT
// The host consumer prints its one line to stdout.
#include <cstdio>

#include "report.hpp"

namespace consumer {

void report(const Summary& s) {
    if (!s.ok) {
        std::printf("earshot consumer FAILED: %s\n", s.failure);
        return;
    }
    std::printf(
        "earshot consumer ok: filtered u = (%.3f m/s^2, %.3f rad/s), barrier row lgH2.u - rhs = %.1e (nominal %.3f); "
        "loop reached the goal in %u ticks, min clearance %.3f m\n",
        static_cast<double>(s.accelMps2), static_cast<double>(s.omegaRadps), static_cast<double>(s.slackM),
        static_cast<double>(s.nominalSlackM), static_cast<unsigned>(s.ticks), static_cast<double>(s.minClearanceM));
}

}  // namespace consumer
