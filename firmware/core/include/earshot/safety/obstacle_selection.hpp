// SPDX-License-Identifier: MIT
#pragma once
// When the world holds more obstacles than the filter's capacity, keep the most critical ones:
// the kMaxObstacles with the smallest barrier value h1 (circle of the inflated radius) at the
// robot's position. The rest are counted, never silently ignored.
#include "earshot/math/types.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::safety {

/// Copies at most kMaxObstacles of `all[0..count)` into `selected`: all of them if they fit, else those with the smallest h1 = |p - c|^2 / (r + dBase z)^2 - 1, in
/// ascending h1. Bounded: O(count * kMaxObstacles). Obstacles with non-finite or non-positive
/// data are kept first (the filter then rejects the tick as invalid input: fail safe).
/// @return how many obstacles were left out.
int selectMostCritical(const Obstacle* all, int count, const Vec2f& position, float risk,
                       Vector<Obstacle, kMaxObstacles>& selected);

}  // namespace earshot::safety
