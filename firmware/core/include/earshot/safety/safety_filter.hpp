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

#ifndef EARSHOT_MAX_WALLS
#define EARSHOT_MAX_WALLS 8
#endif

inline constexpr int kMaxObstacles = EARSHOT_MAX_OBSTACLES;
inline constexpr int kMaxWalls = EARSHOT_MAX_WALLS;
inline constexpr int kMaxRows = kMaxObstacles + kMaxWalls;  ///< one QP row per barrier
static_assert(kMaxRows <= qp::kMaxSupportedRows, "one QP row per obstacle and wall");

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

/// A wall segment a-b kept at a clearance (robot radius plus half the wall's thickness). Walls
/// are barriers too (capsules, cbf::SegmentBarrier) but are never inflated by risk.
struct Wall {
    Vec2f a = Vec2f::Zero();
    Vec2f b = Vec2f::Zero();
    float clearanceM = 0.1f;  ///< > 0
};

struct FilterParams {
    float c1 = 3.0f;
    float c2 = 1.0f;
    float dtS = 0.1f;          ///< control period, for the velocity command
    float aspect = 1.8f;       ///< ellipse major/minor ratio (>= 1)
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
};

struct FilterInputs {
    UnicycleState state{};
    Vec2f goal = Vec2f::Zero();  ///< current target waypoint (aligns the ellipses)
    /// When set, the nominal command steers to steerTarget instead of goal (an escape sub-goal
    /// from DeadlockResolver); the barriers stay aligned to the waypoint, so they do not turn.
    bool steerOverride = false;
    Vec2f steerTarget = Vec2f::Zero();
    std::array<Obstacle, kMaxObstacles> obstacles{};
    int obstacleCount = 0;
    BarrierMode mode = BarrierMode::Elliptical;
    float risk = 0.0f;  ///< audio risk z in [0, 1]: inflation d = dBase * z for every obstacle
    /// dz/dt [1/s] over the coming tick (a rate-limited inflation, InflationGovernor). Non-zero
    /// adds the barrier's time derivative to the constraint, so inflating stays a CBF.
    float riskRate = 0.0f;
    std::array<Wall, kMaxWalls> walls{};
    int wallCount = 0;
};

enum class FilterStatus : std::uint8_t {
    Ok,            ///< QP optimal (or mode Nominal)
    Infeasible,    ///< QP infeasible: least-critical rows dropped (qp::Result semantics)
    InvalidInput,  ///< non-finite or out-of-range input: braking command, no steering
};

/// Which level of the relaxation chain produced u (FilterParams::relax; docs/safety.md).
enum class Relaxation : std::uint8_t {
    None,              ///< every barrier at its full (inflated) size
    InflationScaled,   ///< inflation scaled down to inflationScale (< 1) for this tick
    RowsDropped,       ///< physical sizes, and even those infeasible: least critical rows dropped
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
    Vec2f gradH1 = Vec2f::Zero();  ///< dh1/dp: the barrier's outward normal direction
};

struct FilterOutputs {
    Vec2f u = Vec2f::Zero();     ///< [a m/s^2, omega rad/s], always finite and inside the box
    Vec2f uNom = Vec2f::Zero();
    FilterStatus status = FilterStatus::Ok;
    qp::Status qpStatus = qp::Status::Optimal;
    std::array<BarrierReport, kMaxObstacles> barriers{};
    int barrierCount = 0;
    std::array<BarrierReport, kMaxWalls> walls{};  ///< wall barriers (semi-axes: the clearance)
    int wallCount = 0;
    Relaxation relaxation = Relaxation::None;
    float inflationScale = 1.0f;  ///< fraction of the requested inflation actually enforced
    bool recovering = false;      ///< u_nom replaced by the recovery command (robot inside a barrier)
    float vCommandMps = 0.0f;    ///< v + a dt, for robots that take first-order commands
    float dtS = 0.1f;            ///< period the velocity command is meant for
};

/// Cumulative fault counters (saturating).
struct FilterFaults {
    std::uint32_t invalidInput = 0;
    std::uint32_t infeasible = 0;
    std::uint32_t droppedRows = 0;
    std::uint32_t inflationScaled = 0;  ///< ticks the relaxation chain scaled the inflation down
    std::uint32_t recovering = 0;       ///< ticks spent recovering from inside a barrier
};

class SafetyFilter {
public:
    explicit SafetyFilter(const FilterParams& params = FilterParams{});

    /// One control tick. Invalid input (any non-finite field, non-positive radius, negative
    /// dBase, obstacleCount outside [0, kMaxObstacles], risk outside [0, 1] or NaN) gives
    /// status InvalidInput and the braking command a = clamp(-v/dt) (0 if v is not finite),
    /// omega = 0, vCommand = 0, and is counted.
    [[nodiscard]] FilterOutputs step(const FilterInputs& inputs);

    /// The same, writing into `outputs` in place (no 1.3 KB temporary: the MCU loop's form).
    void step(const FilterInputs& inputs, FilterOutputs& outputs);

    /// The same computation as step() without touching the fault counters (for look-ahead,
    /// e.g. the inflation governor probing a candidate rate).
    [[nodiscard]] FilterOutputs evaluate(const FilterInputs& inputs) const;
    void evaluate(const FilterInputs& inputs, FilterOutputs& outputs) const;
    /// The same with risk and riskRate taken from the arguments instead of `inputs` (look-ahead
    /// without copying the 1 KB inputs).
    void evaluate(const FilterInputs& inputs, float risk, float riskRate, FilterOutputs& outputs) const;

    [[nodiscard]] const FilterParams& params() const { return params_; }
    [[nodiscard]] const FilterFaults& faults() const { return faults_; }

    /// The barrier the filter builds for one obstacle (exposed for tests, plots and telemetry).
    [[nodiscard]] static cbf::QuadraticBarrier barrierFor(const Obstacle& obstacle, BarrierMode mode,
                                                         float inflationM, float aspect,
                                                         const Vec2f& goal, float* semiMajorM,
                                                         float* semiMinorM, float* phiRad,
                                                         float goalClearanceM = 0.0f);

private:
    using RowProblem = qp::BasicProblem<kMaxRows>;
    /// Evaluates every barrier at `inflationScale` of the requested inflation into out's
    /// reports and the QP rows (most critical first); order maps rows to barriers.
    void assemble(const FilterInputs& in, float risk, float riskRate, float inflationScale, FilterOutputs& out,
                  RowProblem& problem, std::uint8_t* order) const;

    FilterParams params_;
    FilterFaults faults_{};
};

}  // namespace earshot::safety
