// SPDX-License-Identifier: MIT
#pragma once
// What the safety filter reports each tick: the command, its status, which relaxation produced
// it, and one report per barrier (obstacles in World order, walls separately).
#include <cstdint>

#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"
#include "earshot/qp/qp2.hpp"
#include "earshot/safety/world.hpp"

namespace earshot::safety {

enum class FilterStatus : std::uint8_t {
    Ok,            ///< QP optimal (or mode Nominal)
    Infeasible,    ///< QP infeasible: least-critical rows dropped (qp::Result semantics)
    InvalidInput,  ///< non-finite or out-of-range input: braking command, no steering
};

/// Which level of the relaxation chain produced u (FilterParams::relax; docs/safety.md), or the
/// paper modes' physical fallback.
enum class Relaxation : std::uint8_t {
    None,             ///< every barrier at its full (inflated) size
    InflationScaled,  ///< inflation scaled down to inflationScale (< 1) for this tick
    RowsDropped,      ///< physical sizes, and even those infeasible: least critical rows dropped
    /// u from the physical fallback (physical_fallback.hpp). Relax off (the paper modes): for an
    /// infeasible QP (status Infeasible) or a robot inside a barrier (status Ok). Relax on: when
    /// even the physical circles are infeasible (status Infeasible), instead of dropping rows.
    PhysicalFallback,
    /// Relax on, elliptical: the ellipses at their physical size infeasible, the physical
    /// circles (radius r plus the hold margin) feasible and enforced.
    PhysicalCircles,
};

/// Per-barrier report (index matches the obstacle or wall index in the World).
struct BarrierReport {
    float h1 = 0.0f;
    float h2 = 0.0f;
    Vec2f lgH2 = Vec2f::Zero();  ///< constraint row: lgH2 . u >= rhs
    float rhs = 0.0f;
    float semiMajorM = 0.0f;  ///< along phi (equals semiMinorM for circles)
    float semiMinorM = 0.0f;
    float phiRad = 0.0f;
    bool dropped = false;          ///< row dropped by the infeasible fallback
    Vec2f gradH1 = Vec2f::Zero();  ///< dh1/dp: the barrier's outward normal direction
};

struct FilterOutputs {
    Vec2f u = Vec2f::Zero();  ///< [a m/s^2, omega rad/s], always finite and inside the box
    Vec2f uNom = Vec2f::Zero();
    FilterStatus status = FilterStatus::Ok;
    qp::Status qpStatus = qp::Status::Optimal;
    Vector<BarrierReport, kMaxObstacles> barriers;  ///< obstacle barriers
    Vector<BarrierReport, kMaxWalls> walls;         ///< wall barriers (semi-axes: the clearance)
    Relaxation relaxation = Relaxation::None;
    float inflationScale = 1.0f;  ///< fraction of the requested inflation actually enforced
    bool recovering = false;      ///< u_nom replaced by the recovery command (robot inside a barrier)
    float vCommandMps = 0.0f;     ///< v + a dt, for robots that take first-order commands
    float dtS = 0.1f;             ///< period the velocity command is meant for
};

/// Resets every scalar of `out` to its start-of-tick value and empties the reports, in place (a
/// FilterOutputs temporary is 1.3 KB of stack on the MCU); the report entries themselves keep
/// stale values that are no longer part of the result.
inline void resetOutputs(FilterOutputs& out, float dtS) {
    out.u = Vec2f::Zero();
    out.uNom = Vec2f::Zero();
    out.status = FilterStatus::Ok;
    out.qpStatus = qp::Status::Optimal;
    out.barriers.clear();
    out.walls.clear();
    out.relaxation = Relaxation::None;
    out.inflationScale = 1.0f;
    out.recovering = false;
    out.vCommandMps = 0.0f;
    out.dtS = dtS;
}

}  // namespace earshot::safety
