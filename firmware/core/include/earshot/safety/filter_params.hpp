// SPDX-License-Identifier: MIT
#pragma once
// The safety filter's fixed parameters: barrier shape, CBF gains, the nominal controller and the
// beyond-paper options (docs/safety.md). The control period is passed separately (ControlPeriod).
#include <cstdint>

#include "earshot/control/nominal.hpp"
#include "earshot/math/types.hpp"
#include "earshot/qp/qp2.hpp"

namespace earshot::safety {

enum class BarrierMode : std::uint8_t {
    Nominal,     ///< no filter: u = u_nom
    Circular,    ///< circle of radius r + d
    Elliptical,  ///< goal-aligned ellipse, semi-axes aspect*r + d (along phi) and r + d
};

struct FilterParams {
    BarrierMode mode = BarrierMode::Elliptical;
    float c1 = 3.0f;
    float c2 = 1.0f;
    float aspect = 1.8f;  ///< ellipse major/minor ratio (>= 1)
    control::NominalGains nominal{};
    Vec2f qpWeight = Vec2f::Ones();  ///< diag(W) of the QP cost
    qp::Tolerances tolerances{};
    /// Never-infeasible relaxation chain (docs/safety.md). Off: the paper's filter, whose only
    /// fallback is the QP's (least critical rows dropped).
    bool relax = false;
    /// With relax: a robot inside a barrier (h1 < 0, e.g. started inside an inflated margin)
    /// gets a recovery command instead of u_nom: turn toward the outward normal of the most
    /// violated barrier, then drive out at this speed (docs/safety.md).
    float recoverySpeedMps = 0.3f;
    /// Beyond the paper: a goal-aligned ellipse points its major axis at the waypoint, so an
    /// obstacle near the waypoint can cover it. When > 0, the major semi-axis is shortened so
    /// the ellipse ends this far before the waypoint (never below the minor one). 0: the paper.
    float goalClearanceM = 0.0f;
    /// Beyond the paper: a fixed margin added to every obstacle's semi-axes. The CBF guarantee
    /// is for continuous time; under a 0.1 s zero-order hold a robot creeping along a barrier
    /// while turning drifts up to ~0.3 mm inside it (measured over 100,000 random fields), so
    /// a few millimetres keep the physical radius clear. 0: the paper.
    float holdMarginM = 0.0f;
    /// Beyond the paper: when > 0, an ellipse's major semi-axis reaches at most this far beyond
    /// its minor one. With planned routes (docs/navigation.md) it is the planning clearance, so
    /// an ellipse never covers a route that keeps that clearance from the circle. 0: the paper.
    float majorCapM = 0.0f;
};

}  // namespace earshot::safety
