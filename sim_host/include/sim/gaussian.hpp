// SPDX-License-Identifier: MIT
#pragma once
// Standard normal numbers from an Rng, deterministic across platforms up to libm's last bits
// (Box-Muller; both values of each pair are used, as the renderers draw millions per trial).
#include <cmath>

#include "sim/rng.hpp"

namespace sim {

class Gaussian {
public:
    explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
    [[nodiscard]] double next() {
        if (hasSpare_) {
            hasSpare_ = false;
            return spare_;
        }
        const double u1 = 1.0 - rng_.uniform01();  // (0, 1]: the log stays finite
        const double u2 = rng_.uniform01();
        const double r = std::sqrt(-2.0 * std::log(u1));
        spare_ = r * std::sin(2.0 * M_PI * u2);
        hasSpare_ = true;
        return r * std::cos(2.0 * M_PI * u2);
    }
    [[nodiscard]] Rng& rng() { return rng_; }

private:
    Rng rng_;
    double spare_ = 0.0;
    bool hasSpare_ = false;
};

}  // namespace sim
