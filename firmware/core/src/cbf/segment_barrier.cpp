// SPDX-License-Identifier: MIT
#include "earshot/cbf/segment_barrier.hpp"

namespace earshot::cbf {

BarrierGeometry geometryOf(const SegmentBarrier& segment, const Vec2f& position) {
    const float ex = segment.b.x() - segment.a.x();
    const float ey = segment.b.y() - segment.a.y();
    const float len2 = ex * ex + ey * ey;
    const float px = position.x() - segment.a.x();
    const float py = position.y() - segment.a.y();
    // Closest point a + s (b - a), s clamped to [0, 1]; beside the segment the distance has no
    // curvature along it, beyond the ends it is a circle's.
    float s = len2 > 0.0f ? (px * ex + py * ey) / len2 : 0.0f;
    const bool beside = s > 0.0f && s < 1.0f;
    s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
    const float dx = px - s * ex;
    const float dy = py - s * ey;
    const float inv = 1.0f / (segment.clearanceM * segment.clearanceM);
    const float h1 = (dx * dx + dy * dy) * inv - 1.0f;
    const Vec2f grad(2.0f * dx * inv, 2.0f * dy * inv);
    if (beside) {
        const float ux2 = ex * ex / len2;
        const float uy2 = ey * ey / len2;
        const float uxy = ex * ey / len2;
        return BarrierGeometry{
            h1,  grad, 2.0f * inv * (1.0f - ux2), -2.0f * inv * uxy, 2.0f * inv * (1.0f - uy2), 0.0f, Vec2f(0.0f, 0.0f),
            0.0f};
    }
    return BarrierGeometry{h1, grad, 2.0f * inv, 0.0f, 2.0f * inv, 0.0f, Vec2f(0.0f, 0.0f), 0.0f};
}

}  // namespace earshot::cbf
