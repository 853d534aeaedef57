// SPDX-License-Identifier: MIT
#pragma once
// Wall barriers: a segment kept at a clearance, a capsule.
#include "earshot/cbf/barrier_geometry.hpp"
#include "earshot/math/types.hpp"

namespace earshot::cbf {

/// A wall as a capsule: the segment a-b with a clearance radius. h1 = dist(p, ab)^2 / R^2 - 1.
/// h1 is C1 everywhere; its Hessian is 2(I - t t^T)/R^2 beside the segment (t its unit
/// direction) and 2I/R^2 beyond the end points. A degenerate segment (a == b) is a circle.
struct SegmentBarrier {
    Vec2f a = Vec2f::Zero();
    Vec2f b = Vec2f::Zero();
    float clearanceM = 0.1f;  ///< > 0
};

[[nodiscard]] BarrierGeometry geometryOf(const SegmentBarrier& segment, const Vec2f& position);

}  // namespace earshot::cbf
