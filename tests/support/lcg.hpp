// SPDX-License-Identifier: MIT
#pragma once
// A small deterministic generator for the tests (they must not depend on <random>'s
// implementation): Knuth's 64-bit LCG.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace support {

struct Lcg {
    std::uint64_t s;

    std::uint64_t next() {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return s;
    }
    /// Uniform in [0, 1) with 53 bits.
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    /// Standard normal (Box-Muller).
    double normal() {
        const double u1 = std::max(uniform(), 1e-12);
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    }
    /// Uniform integer in [0, n), from the high bits.
    int below(int n) { return static_cast<int>((next() >> 33) % static_cast<std::uint64_t>(n)); }
};

}  // namespace support
