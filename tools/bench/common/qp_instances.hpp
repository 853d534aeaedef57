// SPDX-License-Identifier: MIT
#pragma once
// The random feasible QP instances shared by qp_bench and loop_bench (docs/qp.md, "Speed"): box
// |a| <= 2.5, |omega| <= 1; u_nom uniform in 1.2x the box; G_i a random unit normal;
// b_i = min(G_i . p - 0.05, G_i . u_nom + U(-1, 1)), p strictly feasible in 0.8x the box.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "earshot/qp/qp2.hpp"

namespace bench {

inline std::vector<earshot::qp::Problem> makeQpInstances(int m, int count, std::uint64_t seed) {
    using earshot::Vec2f;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::vector<earshot::qp::Problem> out(static_cast<std::size_t>(count));
    for (auto& p : out) {
        p.lower = Vec2f(-2.5f, -1.0f);
        p.upper = Vec2f(2.5f, 1.0f);
        p.target = Vec2f((2 * u01(rng) - 1) * 3.0f, (2 * u01(rng) - 1) * 1.2f);
        const Vec2f feasible((2 * u01(rng) - 1) * 2.0f, (2 * u01(rng) - 1) * 0.8f);
        p.count = m;
        for (int i = 0; i < m; ++i) {
            const float ang = (2 * u01(rng) - 1) * 3.14159265f;
            const Vec2f g(std::cos(ang), std::sin(ang));
            const float b = std::min(g.dot(feasible) - 0.05f, g.dot(p.target) + (2 * u01(rng) - 1));
            p.rows[static_cast<unsigned>(i)] = {g, b};
        }
    }
    return out;
}

}  // namespace bench
