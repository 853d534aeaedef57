// SPDX-License-Identifier: MIT
#pragma once
// Everything the control loop needs that does not change while it runs.
#include <cstdint>

#include "earshot/app/external_nominal.hpp"
#include "earshot/app/odometry_monitor.hpp"
#include "earshot/app/route_stage.hpp"
#include "earshot/app/state_estimator.hpp"
#include "earshot/container/vector.hpp"
#include "earshot/control/waypoint_tracker.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/deadlock_resolver.hpp"
#include "earshot/safety/filter_params.hpp"
#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/world.hpp"
#include "earshot/timing/control_period.hpp"

#ifndef EARSHOT_MAX_WORLD_OBSTACLES
#define EARSHOT_MAX_WORLD_OBSTACLES 64
#endif

namespace earshot::app {

/// Obstacles the loop can be given; the filter takes the safety::kMaxObstacles most critical of
/// them each tick when there are more (safety::selectMostCritical), and counts the rest.
inline constexpr int kMaxWorldObstacles = EARSHOT_MAX_WORLD_OBSTACLES;
static_assert(kMaxWorldObstacles >= safety::kMaxObstacles, "the world holds at least the filter's capacity");

/// Where a tick's nominal command comes from.
enum class NominalSource : std::uint8_t {
    Tracker,   ///< the waypoint tracker (and the route stage): the loop drives to its waypoints
    External,  ///< hal::CommandSource (a planner's cmd_vel): the loop filters what it is given
};

struct LoopConfig {
    ControlPeriod period{};  ///< the one control period every stage derives its timing from
    safety::FilterParams filter{};
    Vector<safety::Obstacle, kMaxWorldObstacles> obstacles;
    Vector<Vec2f, control::kMaxWaypoints> waypoints;
    float reachToleranceM = 0.25f;
    OdometryLimits odometry{};
    // Beyond the paper (docs/safety.md); all off = the paper's filter. filter.relax turns on
    // the relaxation chain and the recovery from inside a barrier.
    Vector<safety::Wall, safety::kMaxWalls> walls;  ///< walls as barriers
    bool governInflation = false;                   ///< rate-limited, safe-set-preserving inflation
    safety::GovernorParams governor{};
    bool resolveDeadlocks = false;  ///< escape sub-goals when stalled in front of a barrier
    safety::DeadlockParams deadlock{};
    bool planRoutes = false;  ///< route planning around obstacles and walls (RouteStage)
    RouteParams route{};
    /// External: the tracker, the route stage and the deadlock resolver are not used; the
    /// ellipses align to the last waypoint (the origin if there is none).
    NominalSource nominal = NominalSource::Tracker;
    ExternalCommandLimits external{};
    /// Latency compensation and noise averaging of the odometry (off: the sample as it is).
    EstimatorConfig estimator{};
};

/// Makes the robot `marginM` larger for every stage that keeps clear of obstacles and walls
/// (filter, guards, route planning): each obstacle radius and wall clearance grows by it. The
/// composition root calls it once with safety::robustMargin(...).total.
void growRobot(LoopConfig& config, float marginM);

}  // namespace earshot::app
