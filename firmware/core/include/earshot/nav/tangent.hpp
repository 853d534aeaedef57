// SPDX-License-Identifier: MIT
#pragma once
// The common tangent of two circles that a route uses to go from one to the other: it leaves
// circle i turning in direction si and arrives on circle j turning in direction sj (+1
// counter-clockwise: the circle on the robot's left; -1 clockwise). A point is a circle of
// radius 0. No trigonometry: the tangent normal is the centre line rotated by acos(delta).
#include <cmath>

#include "earshot/math/types.hpp"

namespace earshot::nav {

struct Tangent {
    Vec2f departNormal = Vec2f::Zero();  ///< unit normal of circle i at the departure point
    Vec2f depart = Vec2f::Zero();
    Vec2f arrive = Vec2f::Zero();
    Vec2f arriveNormal = Vec2f::Zero();  ///< unit normal of circle j at the arrival point
    float lengthM = 0.0f;
};

/// The centre line of circles i and j, which both tangents leaving i one way share (a
/// deferred pair computes it once).
struct CentreLine {
    Vec2f d = Vec2f::Zero();  ///< c_j - c_i
    float l = 0.0f;           ///< |d|
    Vec2f u = Vec2f::Zero();  ///< d / l
};

/// False when the centres coincide (no tangent).
[[nodiscard]] [[gnu::always_inline]] inline bool centreLine(const Vec2f& ci, const Vec2f& cj, CentreLine& line) {
    line.d = cj - ci;
    line.l = line.d.norm();
    if (!(line.l > 1e-6f)) {
        return false;
    }
    line.u = line.d / line.l;
    return true;
}

/// tangent() on the centre line of ci and cj.
[[nodiscard]] [[gnu::always_inline]] inline bool tangentOn(const CentreLine& line, const Vec2f& ci, float ri, int si,
                                                           const Vec2f& cj, float rj, int sj, Tangent& out) {
    // With n_i the normal at departure and u = si perp(n_i) the direction of travel, the
    // tangent touches circle j at normal n_j = sigma n_i (sigma = si sj) and n_i . d = ri - sigma rj.
    const float sigma = si == sj ? 1.0f : -1.0f;
    const float delta = (ri - sigma * rj) / line.l;
    if (!(delta >= -1.0f && delta <= 1.0f)) {
        return false;
    }
    const Vec2f& u = line.u;
    const float cosA = delta;
    const float sinA = (si > 0 ? -1.0f : 1.0f) * std::sqrt(1.0f - delta * delta);
    const Vec2f n(u.x() * cosA - u.y() * sinA, u.x() * sinA + u.y() * cosA);
    out.departNormal = n;
    out.arriveNormal = n * sigma;
    out.depart = ci + n * ri;
    out.arrive = cj + out.arriveNormal * rj;
    out.lengthM = (out.arrive - out.depart).norm();
    return true;
}

/// False when no such tangent exists (one circle inside the other, or the crossing tangents
/// of overlapping circles). Inline: the planner computes hundreds per plan.
[[nodiscard]] [[gnu::always_inline]] inline bool tangent(const Vec2f& ci, float ri, int si, const Vec2f& cj, float rj,
                                                         int sj, Tangent& out) {
    CentreLine line;
    return centreLine(ci, cj, line) && tangentOn(line, ci, ri, si, cj, rj, sj, out);
}

/// The angle [0, 2 pi) turned from unit normal `from` to unit normal `to` in direction dir.
[[nodiscard]] float turnAngle(const Vec2f& from, const Vec2f& to, int dir);

}  // namespace earshot::nav
