// SPDX-License-Identifier: MIT
#pragma once
// Deterministic random obstacle fields with m obstacles in the paper's 10 m x 5.5 m arena, shared
// by the host loop benchmark (tools/bench/loop) and the Cortex-M loop benchmark
// (hal/mps2/src/main_bench_loop.cpp), so both drive the filter through the same fields.
// Pure and allocation-free: integer LCG, float +, *, compares only (bit-identical on both sides).
#include <cstdint>

#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::benchfield {

inline constexpr float kArenaWidthM = 10.0f;
inline constexpr float kArenaHeightM = 5.5f;
inline constexpr float kStartX = 1.0f;
inline constexpr float kGoalX = 9.0f;
inline constexpr float kDBaseM = 0.2f;    ///< inflation at full risk, as in paper-s2
inline constexpr int kMaxAttempts = 400;  ///< rejection-sampling attempts per obstacle

/// One episode: start pose, one goal on the far side, m obstacles between them.
struct Field {
    UnicycleState start{};
    Vec2f goal = Vec2f::Zero();
    Vector<safety::Obstacle, safety::kMaxObstacles> obstacles;
};

class Lcg {
public:
    explicit Lcg(std::uint32_t seed) : state_(seed * 2654435761u + 12345u) {}
    /// Uniform in [0, 1) with 24 bits.
    float next01() {
        state_ = state_ * 1664525u + 1013904223u;
        return static_cast<float>(state_ >> 8) * (1.0f / 16777216.0f);
    }

private:
    std::uint32_t state_;
};

[[nodiscard]] inline float squaredDistance(const Vec2f& a, const Vec2f& b) {
    const float dx = a.x() - b.x();
    const float dy = a.y() - b.y();
    return dx * dx + dy * dy;
}

/// Episode `episode` of the fields with `count` obstacles (clamped to [0, kMaxObstacles]).
/// Start at x = 1 m and goal at x = 9 m at random heights; obstacle centres uniform in
/// [2.2, 7.8] x [0.6, 4.9] m, radii U(0.25, 0.40) m, kept clear of start and goal (r + 0.8 m) and
/// of each other (gap >= 0.15 m) by rejection; after kMaxAttempts the last draw is kept.
inline void makeField(int count, std::uint32_t episode, Field& out) {
    const int m = count < 0 ? 0 : (count > safety::kMaxObstacles ? safety::kMaxObstacles : count);
    Lcg rng(episode * 977u + static_cast<std::uint32_t>(m) * 65537u + 1u);
    out.start = UnicycleState{kStartX, 1.0f + 3.5f * rng.next01(), 0.0f, 0.0f};
    out.goal = Vec2f(kGoalX, 1.0f + 3.5f * rng.next01());
    const Vec2f start(out.start.x, out.start.y);
    out.obstacles.resize(m);
    for (int i = 0; i < m; ++i) {
        safety::Obstacle o;
        o.dBaseM = kDBaseM;
        for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
            // One draw per statement: the order of a call's arguments is unspecified and differs
            // between the host and the MCU compiler, which would give the two sides other fields.
            const float x = 2.2f + 5.6f * rng.next01();
            const float y = 0.6f + 4.3f * rng.next01();
            o.center = Vec2f(x, y);
            o.radiusM = 0.25f + 0.15f * rng.next01();
            const float keepOut = o.radiusM + 0.8f;
            bool ok = squaredDistance(o.center, start) >= keepOut * keepOut &&
                      squaredDistance(o.center, out.goal) >= keepOut * keepOut;
            for (int j = 0; ok && j < i; ++j) {
                const safety::Obstacle& p = out.obstacles[j];
                const float gap = o.radiusM + p.radiusM + 0.15f;
                ok = squaredDistance(o.center, p.center) >= gap * gap;
            }
            if (ok) {
                break;
            }
        }
        out.obstacles[i] = o;
    }
}

/// The audio risk of the field episodes on the target (no audio there): the paper-s2 jackhammer
/// window, 3 s to 9 s, plus the detector's ~0.1 s on/off delay, as a step. The host uses the
/// detector's real output on the paper-s2 audio instead.
[[nodiscard]] inline float fieldRisk(int tick) { return (tick >= 31 && tick < 92) ? 1.0f : 0.0f; }

}  // namespace earshot::benchfield
