// SPDX-License-Identifier: MIT
#pragma once
// The common tangent of two circles that a route uses to go from one to the other: it leaves
// circle i turning in direction si and arrives on circle j turning in direction sj (+1
// counter-clockwise: the circle on the robot's left; -1 clockwise). A point is a circle of
// radius 0. No trigonometry: the tangent normal is the centre line rotated by acos(delta).
#include "earshot/math/types.hpp"

namespace earshot::nav {

struct Tangent {
    Vec2f departNormal = Vec2f::Zero();  ///< unit normal of circle i at the departure point
    Vec2f depart = Vec2f::Zero();
    Vec2f arrive = Vec2f::Zero();
    Vec2f arriveNormal = Vec2f::Zero();  ///< unit normal of circle j at the arrival point
    float lengthM = 0.0f;
};

/// False when no such tangent exists (one circle inside the other, or the crossing tangents
/// of overlapping circles).
[[nodiscard]] bool tangent(const Vec2f& ci, float ri, int si, const Vec2f& cj, float rj, int sj, Tangent& out);

/// The angle [0, 2 pi) turned from unit normal `from` to unit normal `to` in direction dir.
[[nodiscard]] float turnAngle(const Vec2f& from, const Vec2f& to, int dir);

}  // namespace earshot::nav
