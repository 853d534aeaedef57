// SPDX-License-Identifier: MIT
#pragma once
// A barrier's local second-order model at the robot's position: what backstepping needs from any
// barrier shape (quadratic forms, wall capsules), plus its time variation while it grows.
#include "earshot/math/types.hpp"

namespace earshot::cbf {

/// h1 and its derivatives at one position, plus the time variation when the barrier's size
/// changes at a known rate (risk inflation, docs/safety.md "Time-varying barriers"): rate terms are the
/// derivatives with respect to the inflation times its rate w.
struct BarrierGeometry {
    float h1 = 0.0f;
    Vec2f grad = Vec2f::Zero();      ///< dh1/dp
    float hxx = 0.0f;                ///< d2h1/dx2
    float hxy = 0.0f;                ///< d2h1/dxdy
    float hyy = 0.0f;                ///< d2h1/dy2
    float h1Rate = 0.0f;             ///< dh1/dt at fixed p (= dh1/ddelta * w)
    Vec2f gradRate = Vec2f::Zero();  ///< d(grad)/dt at fixed p
    float h1RateRate = 0.0f;         ///< d2h1/dt2 at fixed p (= d2h1/ddelta2 * w^2; ddelta/dt constant)
};

}  // namespace earshot::cbf
