// SPDX-License-Identifier: MIT
#pragma once
// The control loop: each tick it reads odometry, advances the waypoint tracker, runs
// SafetyFilter::step with the current audio risk, writes the command, publishes telemetry and
// updates LoopStats and fault counters. Ports are passed by reference and owned by the caller
// (the composition root: a board main or the SIL simulator). No heap, no exceptions, float.
#include <array>
#include <cstdint>

#include "earshot/app/loop_stats.hpp"
#include "earshot/control/nominal.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/deadlock_resolver.hpp"
#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "hal/actuator_sink.hpp"
#include "hal/clock.hpp"
#include "hal/odometry_source.hpp"
#include "hal/telemetry.hpp"

#ifndef EARSHOT_MAX_WORLD_OBSTACLES
#define EARSHOT_MAX_WORLD_OBSTACLES 64
#endif

namespace earshot::app {

/// Obstacles the loop can be given (LoopConfig::world); the filter takes the kMaxObstacles most
/// critical of them each tick (safety::selectMostCritical).
inline constexpr int kMaxWorldObstacles = EARSHOT_MAX_WORLD_OBSTACLES;
static_assert(kMaxWorldObstacles >= safety::kMaxObstacles, "the world holds at least the filter's capacity");

/// Everything the loop needs that does not change while it runs.
struct LoopConfig {
    safety::FilterParams filter{};
    safety::BarrierMode mode = safety::BarrierMode::Elliptical;
    std::array<safety::Obstacle, safety::kMaxObstacles> obstacles{};
    int obstacleCount = 0;
    std::array<Vec2f, control::kMaxWaypoints> waypoints{};
    int waypointCount = 0;
    float reachToleranceM = 0.25f;
    std::uint32_t periodUs = 100000;      ///< control period (the filter's dtS, in us)
    std::uint32_t odomMaxAgeUs = 200000;  ///< older odometry is stale: brake
    // Beyond the paper (docs/safety.md); all off = the paper's filter. filter.relax turns on
    // the relaxation chain and the recovery from inside a barrier.
    std::array<safety::Wall, safety::kMaxWalls> walls{};  ///< walls as barriers
    int wallCount = 0;
    bool governInflation = false;  ///< rate-limited, safe-set-preserving inflation
    safety::GovernorParams governor{};
    bool resolveDeadlocks = false;  ///< escape sub-goals when stalled in front of a barrier
    safety::DeadlockParams deadlock{};
    // Fault handling (docs/reliability.md).
    /// More obstacles than the filter holds: worldCount > 0 replaces obstacles/obstacleCount by
    /// the kMaxObstacles most critical of world[0..worldCount) every tick; the rest are counted.
    std::array<safety::Obstacle, kMaxWorldObstacles> world{};
    int worldCount = 0;
    /// Odometry plausibility: a sample is rejected when it moved further than the dynamics allow
    /// since the previous one (dt from the timestamps): |dp| > |v| dt + aMax dt^2 / 2 + posM,
    /// |dv| > aMax dt + velMps, |dtheta| > omegaMax dt + headingRad.
    float odomPosMarginM = 0.05f;
    float odomVelMarginMps = 0.1f;
    float odomHeadingMarginRad = 0.05f;
    int odomStaleTicks = 3;    ///< same sample timestamp for this many ticks: stale
    int odomRecoverTicks = 3;  ///< consecutive good samples needed to leave an odometry fault
};

/// Counted faults (saturating). Each has a documented safe behaviour in tick().
struct LoopFaults {
    std::uint32_t odomNotReady = 0;     ///< no sample: brake on the last good speed
    std::uint32_t odomInvalid = 0;      ///< sample flagged invalid or non-finite: brake
    std::uint32_t odomStale = 0;        ///< sample older than odomMaxAgeUs: brake
    std::uint32_t odomError = 0;        ///< read failed: brake
    std::uint32_t riskInvalid = 0;      ///< risk NaN or outside [0, 1]: use z = 1 (full margin)
    std::uint32_t actuatorError = 0;    ///< write failed (the drive's watchdog takes over)
    std::uint32_t telemetryDropped = 0; ///< publish failed: record lost, loop unaffected
    std::uint32_t filterInvalid = 0;    ///< SafetyFilter reported InvalidInput (it braked)
    std::uint32_t filterInfeasible = 0; ///< QP infeasible (rows dropped, see qp::Result)
    std::uint32_t odomImplausible = 0;  ///< jump beyond the dynamics (LoopConfig margins): brake
    std::uint32_t odomHoldTicks = 0;    ///< good samples braked through while the fault is held
    std::uint32_t audioFault = 0;       ///< ticks with the audio path faulted: z = 1 (full margin)
    std::uint32_t obstaclesDropped = 0; ///< ticks that left obstacles out (world > capacity)
};

enum class TickOutcome : std::uint8_t {
    Filtered,      ///< the safety filter produced the command
    Braked,        ///< odometry unusable: braking command, no steering
    GoalReached,   ///< all waypoints reached: braking command
};

class ControlLoop {
public:
    /// @param clock      time base for timestamps, odometry age and the tick interval
    /// @param execClock  clock used to time the tick's execution (may be the same object; the SIL
    ///                   passes a wall clock here because its `clock` is simulated time)
    /// @param telemetry  optional (nullptr: no records)
    ControlLoop(const LoopConfig& config, const hal::Clock& clock, const hal::Clock& execClock,
                hal::OdometrySource& odometry, hal::ActuatorSink& actuator, hal::Telemetry* telemetry);

    /// One control tick with the audio risk z in [0, 1] (see AudioRisk). Never blocks.
    TickOutcome tick(float risk) { return tick(risk, false); }
    /// Same; audioFault (AudioRisk::faulted(): audio stalled or the detector's fail-safe is on)
    /// forces z = 1 and is counted.
    TickOutcome tick(float risk, bool audioFault);

    [[nodiscard]] const safety::FilterOutputs& lastOutputs() const { return outputs_; }
    [[nodiscard]] const hal::ActuatorCommand& lastCommand() const { return command_; }
    [[nodiscard]] const LoopStats& stats() const { return stats_; }
    [[nodiscard]] const LoopFaults& faults() const { return faults_; }
    [[nodiscard]] const control::WaypointTracker& tracker() const { return tracker_; }
    [[nodiscard]] const safety::SafetyFilter& filter() const { return filter_; }
    [[nodiscard]] float lastRisk() const { return risk_; }
    /// The risk the filter enforced last tick (the governed one when governInflation is on).
    [[nodiscard]] float enforcedRisk() const { return inputs_.risk; }
    [[nodiscard]] float enforcedRiskRate() const { return inputs_.riskRate; }
    [[nodiscard]] const safety::InflationGovernor& governor() const { return governor_; }
    [[nodiscard]] const safety::DeadlockResolver& resolver() const { return resolver_; }
    [[nodiscard]] std::uint32_t tickCount() const { return ticks_; }
    /// True while odometry is faulted (braking) or the fault is being held.
    [[nodiscard]] bool odomFaulted() const { return odomFaulted_; }
    /// Obstacles left out this tick (world larger than the filter's capacity).
    [[nodiscard]] int droppedObstacles() const { return dropped_; }

private:
    void brake(float speedMps);
    /// Classifies this tick's odometry; counts the fault kinds. True: the sample may be used.
    bool checkOdometry(hal::Status status, const hal::OdomSample& odom, std::uint64_t nowUs);

    LoopConfig config_;
    const hal::Clock& clock_;
    const hal::Clock& execClock_;
    hal::OdometrySource& odometry_;
    hal::ActuatorSink& actuator_;
    hal::Telemetry* telemetry_;
    safety::SafetyFilter filter_;
    safety::InflationGovernor governor_;
    safety::DeadlockResolver resolver_;
    control::WaypointTracker tracker_{};
    safety::FilterInputs inputs_{};
    safety::FilterOutputs outputs_{};
    hal::ActuatorCommand command_{};
    LoopStats stats_{};
    LoopFaults faults_{};
    float lastGoodSpeedMps_ = 0.0f;  ///< speed estimate for braking without odometry
    hal::OdomSample prevOdom_{};     ///< previous finite sample (plausibility reference)
    bool havePrevOdom_ = false;
    int sameStampTicks_ = 0;         ///< consecutive ticks without a new sample timestamp
    bool odomFaulted_ = false;
    int goodRun_ = 0;                ///< consecutive good samples since the last fault
    int dropped_ = 0;
    float risk_ = 0.0f;
    std::uint64_t lastStartUs_ = 0;
    std::uint32_t ticks_ = 0;
};

}  // namespace earshot::app
