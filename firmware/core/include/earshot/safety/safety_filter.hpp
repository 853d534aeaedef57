// SPDX-License-Identifier: MIT
#pragma once
// SafetyFilter::step: the one call the control loop makes per tick. Pure: no clock, no I/O.
#include <array>
#include <cstdint>

#include "earshot/cbf/barrier.hpp"
#include "earshot/control/nominal.hpp"
#include "earshot/math/types.hpp"
#include "earshot/qp/qp2.hpp"

#ifndef EARSHOT_MAX_OBSTACLES
#define EARSHOT_MAX_OBSTACLES 16
#endif

namespace earshot::safety {

inline constexpr int kMaxObstacles = EARSHOT_MAX_OBSTACLES;
static_assert(kMaxObstacles <= qp::kMaxHalfPlanes, "one QP row per obstacle");

enum class BarrierMode : std::uint8_t {
    Nominal,     ///< no filter: u = u_nom
    Circular,    ///< circle of radius r + d
    Elliptical,  ///< goal-aligned ellipse, semi-axes aspect*r + d (along phi) and r + d
};

/// A static obstacle: physical radius and the margin added while risk is present.
struct Obstacle {
    Vec2f center = Vec2f::Zero();
    float radiusM = 0.5f;  ///< physical radius, > 0
    float dBaseM = 0.0f;   ///< inflation at full risk (z = 1), >= 0
};

struct FilterParams {
    float c1 = 3.0f;
    float c2 = 1.0f;
    float dtS = 0.1f;          ///< control period, for the velocity command
    float aspect = 1.8f;       ///< ellipse major/minor ratio (>= 1)
    control::NominalGains nominal{};
    Vec2f qpWeight = Vec2f::Ones();  ///< diag(W) of the QP cost
    qp::Tolerances tolerances{};
};

struct FilterInputs {
    UnicycleState state{};
    Vec2f goal = Vec2f::Zero();  ///< current target waypoint
    std::array<Obstacle, kMaxObstacles> obstacles{};
    int obstacleCount = 0;
    BarrierMode mode = BarrierMode::Elliptical;
    float risk = 0.0f;  ///< audio risk z in [0, 1]: inflation d = dBase * z for every obstacle
};

enum class FilterStatus : std::uint8_t {
    Ok,            ///< QP optimal (or mode Nominal)
    Infeasible,    ///< QP infeasible: least-critical rows dropped (qp::Result semantics)
    InvalidInput,  ///< non-finite or out-of-range input: braking command, no steering
};

/// Per-barrier report (index matches the obstacle index in the inputs).
struct BarrierReport {
    float h1 = 0.0f;
    float h2 = 0.0f;
    Vec2f lgH2 = Vec2f::Zero();  ///< constraint row: lgH2 . u >= rhs
    float rhs = 0.0f;
    float semiMajorM = 0.0f;     ///< along phi (equals semiMinorM for circles)
    float semiMinorM = 0.0f;
    float phiRad = 0.0f;
    bool dropped = false;        ///< row dropped by the infeasible fallback
};

struct FilterOutputs {
    Vec2f u = Vec2f::Zero();     ///< [a m/s^2, omega rad/s], always finite and inside the box
    Vec2f uNom = Vec2f::Zero();
    FilterStatus status = FilterStatus::Ok;
    qp::Status qpStatus = qp::Status::Optimal;
    std::array<BarrierReport, kMaxObstacles> barriers{};
    int barrierCount = 0;
    float vCommandMps = 0.0f;    ///< v + a dt, for robots that take first-order commands
    float dtS = 0.1f;            ///< period the velocity command is meant for
};

/// Cumulative fault counters (saturating).
struct FilterFaults {
    std::uint32_t invalidInput = 0;
    std::uint32_t infeasible = 0;
    std::uint32_t droppedRows = 0;
};

class SafetyFilter {
public:
    explicit SafetyFilter(const FilterParams& params = FilterParams{});

    /// One control tick. Invalid input (any non-finite field, non-positive radius, negative
    /// dBase, obstacleCount outside [0, kMaxObstacles], risk outside [0, 1] or NaN) gives
    /// status InvalidInput and the braking command a = clamp(-v/dt) (0 if v is not finite),
    /// omega = 0, vCommand = 0, and is counted.
    [[nodiscard]] FilterOutputs step(const FilterInputs& inputs);

    [[nodiscard]] const FilterParams& params() const { return params_; }
    [[nodiscard]] const FilterFaults& faults() const { return faults_; }

    /// The barrier the filter builds for one obstacle (exposed for tests, plots and telemetry).
    [[nodiscard]] static cbf::QuadraticBarrier barrierFor(const Obstacle& obstacle, BarrierMode mode,
                                                         float inflationM, float aspect,
                                                         const Vec2f& goal, float* semiMajorM,
                                                         float* semiMinorM, float* phiRad);

private:
    FilterParams params_;
    FilterFaults faults_{};
};

}  // namespace earshot::safety
