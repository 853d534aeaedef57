// SPDX-License-Identifier: MIT
#pragma once
// The control loop. Each tick is a straight pipeline (docs/architecture.md):
//   odometry monitor -> risk -> waypoint tracker -> route stage -> filter stage -> actuator and
//   telemetry,
// then the loop statistics. Ports are passed by reference and owned by the caller (the
// composition root: a board main or the SIL simulator). No heap, no exceptions, float.
#include <cstdint>

#include "earshot/app/external_nominal.hpp"
#include "earshot/app/filter_stage.hpp"
#include "earshot/app/loop_config.hpp"
#include "earshot/app/loop_stats.hpp"
#include "earshot/app/odometry_monitor.hpp"
#include "earshot/app/risk_sample.hpp"
#include "earshot/app/state_estimator.hpp"
#include "earshot/control/waypoint_tracker.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "hal/actuator_sink.hpp"
#include "hal/clock.hpp"
#include "hal/command_source.hpp"
#include "hal/odometry_source.hpp"
#include "hal/telemetry.hpp"

namespace earshot::app {

/// Counted faults (saturating). Each has a documented safe behaviour in ControlLoop::tick().
struct LoopFaults {
    OdometryFaults odometry{};           ///< odometry unusable: brake
    ExternalCommandFaults command{};     ///< external command unusable: the filter brakes
    RiskFaults risk{};                   ///< audio faulted or risk invalid: z = 1 (full margin)
    RouteFaults route{};                 ///< unreachable waypoints (braked or skipped), re-plans
    FilterStageFaults filter{};          ///< filter invalid input (braked), infeasible, obstacles left out
    std::uint32_t actuatorError = 0;     ///< write failed (the drive's watchdog takes over)
    std::uint32_t telemetryDropped = 0;  ///< publish failed: record lost, loop unaffected
};

enum class TickOutcome : std::uint8_t {
    Filtered,     ///< the safety filter produced the command
    Braked,       ///< odometry unusable: braking command, no steering
    GoalReached,  ///< all waypoints reached: braking command
    Unreachable,  ///< no route to the current waypoint (RouteStage): braking command
    CommandLost,  ///< external nominal: no usable command, the filter guards a braking command
};

class ControlLoop {
public:
    /// @param clock      time base for timestamps, odometry age and the tick interval
    /// @param execClock  clock used to time the tick's execution (may be the same object; the SIL
    ///                   passes a wall clock here because its `clock` is simulated time)
    /// @param telemetry  optional (nullptr: no records)
    /// @param command    the external command when config.nominal is External (nullptr there:
    ///                   never a command, so every tick brakes and counts it); unused otherwise
    ControlLoop(const LoopConfig& config, const hal::Clock& clock, const hal::Clock& execClock,
                hal::OdometrySource& odometry, hal::ActuatorSink& actuator, hal::Telemetry* telemetry,
                hal::CommandSource* command = nullptr);
    ControlLoop(const ControlLoop&) = delete;
    ControlLoop& operator=(const ControlLoop&) = delete;

    /// One control tick with this tick's audio risk (AudioRisk::update()). A faulted sample or a
    /// z outside [0, 1] is enforced as z = 1 and counted. Never blocks.
    TickOutcome tick(const RiskSample& risk);

    [[nodiscard]] const safety::FilterOutputs& lastOutputs() const { return outputs_; }
    [[nodiscard]] const hal::ActuatorCommand& lastCommand() const { return command_; }
    [[nodiscard]] const LoopStats& stats() const { return stats_; }
    [[nodiscard]] LoopFaults faults() const;
    [[nodiscard]] const control::WaypointTracker& tracker() const { return tracker_; }
    [[nodiscard]] const FilterStage& filterStage() const { return filterStage_; }
    [[nodiscard]] const RouteStage& routeStage() const { return route_; }
    [[nodiscard]] const ExternalNominal& externalNominal() const { return external_; }
    [[nodiscard]] const safety::SafetyFilter& filter() const { return filterStage_.filter(); }
    /// The risk this tick took in, after the fault checks (z = 1 when faulted or invalid).
    [[nodiscard]] float lastRisk() const { return risk_; }
    /// The risk the filter enforced last tick (the governed one when governInflation is on).
    [[nodiscard]] float enforcedRisk() const { return filterStage_.enforcedRisk(); }
    [[nodiscard]] float enforcedRiskRate() const { return filterStage_.enforcedRiskRate(); }
    [[nodiscard]] std::uint32_t tickCount() const { return ticks_; }
    /// True while odometry is faulted (braking) or the fault is being held.
    [[nodiscard]] bool odomFaulted() const { return odometry_.faulted(); }

private:
    void noteTickStart(std::uint64_t startUs);
    void brake(float speedMps);
    /// speedMps: the speed the tick's command starts from (the estimate, or the braking speed);
    /// braked: the tick sent the braking command.
    void actuateAndPublish(std::uint64_t startUs, const hal::OdomSample& odom, float speedMps, bool braked);

    LoopConfig config_;
    float dtS_;
    const hal::Clock& clock_;
    const hal::Clock& execClock_;
    hal::OdometrySource& odometrySource_;
    hal::ActuatorSink& actuator_;
    hal::Telemetry* telemetry_;
    hal::CommandSource* commandSource_;
    OdometryMonitor odometry_;
    ExternalNominal external_;
    Vec2f alignGoal_ = Vec2f::Zero();  ///< external nominal: the point the ellipses align to
    control::WaypointTracker tracker_{};
    RouteStage route_;
    FilterStage filterStage_;
    StateEstimator estimator_;
    safety::FilterOutputs outputs_{};
    hal::ActuatorCommand command_{};
    LoopStats stats_{};
    RiskFaults riskFaults_{};
    std::uint32_t actuatorErrors_ = 0;
    std::uint32_t telemetryDropped_ = 0;
    float risk_ = 0.0f;
    std::uint64_t lastStartUs_ = 0;
    std::uint32_t ticks_ = 0;
};

}  // namespace earshot::app
