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

namespace earshot::app {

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
    TickOutcome tick(float risk);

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

private:
    void brake(float speedMps);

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
    float lastGoodSpeedMps_ = 0.0f;
    float risk_ = 0.0f;
    std::uint64_t lastStartUs_ = 0;
    std::uint32_t ticks_ = 0;
};

}  // namespace earshot::app
