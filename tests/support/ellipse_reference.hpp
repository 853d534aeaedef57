// SPDX-License-Identifier: MIT
#pragma once
// Double-precision h1 of a rotated ellipse, written directly from its definition, for tests.
#include <cmath>

#include "earshot/math/types.hpp"

namespace reference {

/// h1 = (u / A)^2 + (w / B)^2 - 1 in the frame rotated by phi about the centre c.
inline double ellipseH1(const earshot::Vec2f& c, double A, double B, double phi, double x, double y) {
    const double dx = x - c.x(), dy = y - c.y();
    const double u = (std::cos(phi) * dx + std::sin(phi) * dy) / A;
    const double w = (-std::sin(phi) * dx + std::cos(phi) * dy) / B;
    return u * u + w * w - 1.0;
}

}  // namespace reference
