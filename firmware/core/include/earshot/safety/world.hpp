// SPDX-License-Identifier: MIT
#pragma once
// The world the filter keeps the robot out of: obstacles (circles, optionally goal-aligned
// ellipses, inflated with the audio risk) and walls (capsules, never inflated). It changes
// rarely, unlike the per-tick FilterInputs, so the filter takes the two apart.
#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"
#include "earshot/qp/qp2.hpp"

#ifndef EARSHOT_MAX_OBSTACLES
#define EARSHOT_MAX_OBSTACLES 16
#endif
#ifndef EARSHOT_MAX_WALLS
#define EARSHOT_MAX_WALLS 8
#endif

namespace earshot::safety {

inline constexpr int kMaxObstacles = EARSHOT_MAX_OBSTACLES;
inline constexpr int kMaxWalls = EARSHOT_MAX_WALLS;
inline constexpr int kMaxRows = kMaxObstacles + kMaxWalls;  ///< one QP row per barrier
static_assert(kMaxRows <= qp::kMaxSupportedRows, "one QP row per obstacle and wall");

/// A static obstacle: physical radius and the margin added while risk is present.
struct Obstacle {
    Vec2f center = Vec2f::Zero();
    float radiusM = 0.5f;  ///< physical radius, > 0
    float dBaseM = 0.0f;   ///< inflation at full risk (z = 1), >= 0
};

/// A wall segment a-b kept at a clearance (robot radius plus half the wall's thickness). Walls
/// are barriers too (capsules, cbf::SegmentBarrier) but are never inflated by risk.
struct Wall {
    Vec2f a = Vec2f::Zero();
    Vec2f b = Vec2f::Zero();
    float clearanceM = 0.1f;  ///< > 0
};

struct World {
    Vector<Obstacle, kMaxObstacles> obstacles;
    Vector<Wall, kMaxWalls> walls;
};

}  // namespace earshot::safety
