// SPDX-License-Identifier: MIT
#pragma once
// Sub-sample peak location from three equally spaced samples.

namespace earshot::audio {

/// Offset of the vertex of the parabola through (-h, ym), (0, y0), (h, yp), clamped to [-h, h].
/// Not concave (flat, convex or NaN): 0 if y0 is the largest, else h towards the larger neighbour.
[[nodiscard]] inline float parabolicVertexOffset(float ym, float y0, float yp, float h) {
    const float curvature = ym - 2.0f * y0 + yp;
    if (!(curvature < 0.0f)) {
        if (!(yp > y0 || ym > y0)) {
            return 0.0f;
        }
        return yp > ym ? h : -h;
    }
    const float offset = 0.5f * h * (ym - yp) / curvature;
    return offset > h ? h : (offset < -h ? -h : offset);
}

}  // namespace earshot::audio
