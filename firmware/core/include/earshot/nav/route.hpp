// SPDX-License-Identifier: MIT
#pragma once
// A planned route: the points the robot steers through, ending at the goal.
#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"

namespace earshot::nav {

inline constexpr int kMaxRoutePoints = 48;

struct Route {
    /// Tangent points and the corners of the polygons that follow each arc from outside (its
    /// edges touch the arc's circle), then the goal. The start is not included.
    Vector<Vec2f, kMaxRoutePoints> points;
    float lengthM = 0.0f;   ///< length of the planned tangents and arcs
    bool complete = false;  ///< false: more points than kMaxRoutePoints; the last kept is not the goal
};

}  // namespace earshot::nav
