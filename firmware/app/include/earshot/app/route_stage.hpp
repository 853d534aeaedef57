// SPDX-License-Identifier: MIT
#pragma once
// The route stage of a tick (docs/navigation.md): between the waypoint tracker and the filter
// stage it hands the filter the next point of a route to the current waypoint (update()), and
// after the filter stage it plans that route through the known obstacles and walls, in what
// the tick has left (work()). It re-plans on a new waypoint, after a deadlock
// escape, and when the way to the next point stays blocked; a waypoint with no route is
// unreachable, and then the robot stops or skips it (RouteParams::onUnreachable). Without
// planning (the paper's controllers) the target is the waypoint itself.
#include <cstdint>

#include "earshot/control/waypoint_tracker.hpp"
#include "earshot/math/types.hpp"
#include "earshot/nav/planning_map.hpp"
#include "earshot/nav/route_planner.hpp"
#include "earshot/safety/world.hpp"
#include "earshot/timing/control_period.hpp"

namespace earshot::app {

enum class OnUnreachable : std::uint8_t {
    Stop,  ///< brake and stay stopped
    Skip,  ///< give the waypoint up and go on to the next one (stop after the last)
};

struct RouteParams {
    nav::MapParams map{};              ///< planning clearance beyond the full margins
    float fallbackClearanceM = 0.04f;  ///< tried when no route keeps map.clearanceM
    /// Work units a whole tick may take (about 100 Cortex-M4 instructions each): the route
    /// stage plans in what the filter stage and its own following leave of them.
    int tickWork = 220;
    float advanceRadiusM = 0.3f;  ///< a route point within this distance is passed
    float blockedTimeS = 1.5f;  ///< re-plan once the way to the next point is blocked (or the robot stalled) this long
    float stallSpeedMps = 0.02f;  ///< slower than this counts as stalled
    OnUnreachable onUnreachable = OnUnreachable::Stop;
};

enum class RouteStatus : std::uint8_t {
    Direct,       ///< no planning: the target is the waypoint
    Planning,     ///< a plan is being made (the robot slows to a stop meanwhile)
    Following,    ///< following a planned route
    Unreachable,  ///< the waypoint has no route: stopped
};

/// Counted route events (saturating).
struct RouteFaults {
    std::uint32_t unreachable = 0;       ///< waypoints found to have no route
    std::uint32_t exhausted = 0;         ///< searches that ran out of capacity (treated as no route)
    std::uint32_t replans = 0;           ///< plans started after the first for a waypoint
    std::uint32_t obstaclesIgnored = 0;  ///< plans that left obstacles out (world > planner capacity)
};

struct RouteTarget {
    Vec2f point = Vec2f::Zero();
    bool stop = false;         ///< the final goal: arrive to a stop
    bool unreachable = false;  ///< no route to the current waypoint: brake
    bool hold = false;         ///< planning: `point` is a stopping point just ahead
};

class RouteStage {
public:
    /// `obstacles` and `walls` are the loop's world (kept by pointer; they must outlive the
    /// stage). Planning is on when `plan` is set.
    RouteStage(bool plan, const RouteParams& params, ControlPeriod period, const safety::Obstacle* obstacles,
               int obstacleCount, const safety::Wall* walls, int wallCount);

    /// This tick's target for the robot at `state`, heading for tracker.current(). With
    /// OnUnreachable::Skip the tracker is advanced past an unreachable waypoint. `escaping`:
    /// the deadlock resolver is steering an escape (a re-plan follows its end). Chooses only:
    /// the planning itself is work()'s.
    RouteTarget update(const UnicycleState& state, control::WaypointTracker& tracker, bool escaping);
    /// The tick's planning, after the filter: `unitsLeft` is what the tick's other stages left
    /// of RouteParams::tickWork (the planner gets at least its largest step). A plan found here is followed
    /// from the next tick's update(); a waypoint found unreachable is given up there.
    void work(const control::WaypointTracker& tracker, int unitsLeft);

    [[nodiscard]] RouteStatus status() const { return status_; }
    [[nodiscard]] const nav::Route& route() const { return route_; }
    [[nodiscard]] int routeIndex() const { return index_; }
    [[nodiscard]] const RouteFaults& faults() const { return faults_; }
    [[nodiscard]] const nav::RoutePlanner& planner() const { return planner_; }
    /// Waypoints given up as unreachable (OnUnreachable::Skip).
    [[nodiscard]] int skipped() const { return skipped_; }

private:
    /// Work units of PlanningMap::begin(), RoutePlanner::straight() and RoutePlanner::begin()
    /// (their O(shapes) parts): each runs in a tick whose budget still holds it.
    static constexpr int kMapBeginWork = 48;
    static constexpr int kStraightWork = 12;
    static constexpr int kPlannerBeginWork = 30;
    /// Cortex-M4 instructions of a tick's work unit (RouteParams::tickWork, FilterStage) and of
    /// a unit of the map and the planner, above what most of their steps cost (fw_bench_route,
    /// docs/navigation.md): their units are counted per step and are not all the same size.
    static constexpr int kTickUnitInsns = 100;
    static constexpr int kPlanUnitInsns = 120;
    /// Ticks a pending plan may go without progress before its next step runs regardless.
    static constexpr int kMaxStarvedTicks = 2;
    /// Sight tests (inView) a tick while following, and the work units the following takes
    /// (those tests, wayBlocked and the filter stage's aim along a barrier) from what the tick
    /// leaves for planning.
    static constexpr int kViewChecks = 1;
    static constexpr int kFollowWork = 20;
    /// Turning faster than this [rad/s] is not stalled.
    static constexpr float kStallTurnRate = 0.05f;

    /// work() within `budget` planner units (spent, or set to 0).
    void workSome(const control::WaypointTracker& tracker, int& budget);
    void startPlan(const Vec2f& from, const Vec2f& goal, float clearanceM);
    /// Sets up a plan from `from` to `goal` for planSome() (no work yet).
    void prepareJob(const Vec2f& from, const Vec2f& goal, float clearanceM);
    /// Builds the map, then searches it, within `budget` units (spent, or set to 0).
    nav::PlanStatus planSome(int& budget);
    /// The target while planning: slow to a stop on the current heading.
    [[nodiscard]] static RouteTarget hold(const UnicycleState& state);
    /// Checks the legs of the waypoint list for a route at all (PlanningMap::separated), within
    /// the tick's budget, before the first plan, so that a waypoint with none is known within a
    /// few ticks of the start, not when the robot gets there.
    void checkNextLeg(const control::WaypointTracker& tracker, int& budget);
    /// Follows `route` from its first point.
    void follow(const nav::Route& route);
    /// While following: the legs still to check, then the next waypoint's route in advance.
    void workWhileFollowing(const control::WaypointTracker& tracker, int budget);
    /// A plan for the current waypoint takes the map and the planner from the work ahead.
    void takeMap();
    [[nodiscard]] bool wayBlocked(const Vec2f& from, const Vec2f& to) const;
    [[nodiscard]] bool inView(const Vec2f& from, const Vec2f& to, float clearanceM) const;
    [[nodiscard]] RouteTarget giveUp(const UnicycleState& state, control::WaypointTracker& tracker);

    bool plan_;
    RouteParams params_;
    float dtS_;
    safety::World world_;
    nav::PlanningMap map_;  ///< the plan's map, or the leg check's before the first plan
    nav::RoutePlanner planner_;
    RouteStatus status_;
    RouteFaults faults_{};
    int waypoint_ = -1;  ///< the tracker index the plan is for
    int index_ = 0;      ///< next route point
    float clearanceM_ = 0.0f;
    float blockedS_ = 0.0f;
    bool wasEscaping_ = false;
    bool followedThisTick_ = false;  ///< update() ran the following (kFollowWork of the tick)
    bool giveUpPending_ = false;
    int starvedTicks_ =
        0;  ///< ticks in a row a pending plan made no progress (work())      ///< work() found the waypoint unreachable: update() gives it up
    Vec2f position_ = Vec2f::Zero();  ///< the robot's position at the last update()
    float lastTheta_ = 0.0f;          ///< the heading a tick ago (turning in place is not stalling)
    int skipped_ = 0;
    int legsChecked_ = 0;
    bool legBuilding_ = false;    ///< the map is being built for leg legsChecked_
    bool searching_ = false;      ///< the plan's map is ready and the planner has begun
    bool straightTried_ = false;  ///< the plan's straight line was tested
    bool jobBegun_ = false;       ///< the plan's map has begun (PlanningMap::begin)
    Vec2f jobFrom_ = Vec2f::Zero();
    Vec2f jobGoal_ = Vec2f::Zero();
    float jobClearanceM_ = 0.0f;
    nav::Route route_{};     ///< the route being followed
    int routeFor_ = -1;      ///< the waypoint route_ leads to (-1: none)
    nav::Route next_{};      ///< the next waypoint's route, planned in advance
    int nextFor_ = -1;       ///< the waypoint next_ (or a failed plan ahead) is for
    int nextPlanning_ = -1;  ///< the waypoint being planned ahead
    bool nextReady_ = false;
    float nextClearanceM_ = 0.0f;
    Vec2f legFrom_ = Vec2f::Zero();  ///< where the next leg to check starts
    std::uint32_t noRoute_ = 0;      ///< waypoints (bit k) found to have no route
};

}  // namespace earshot::app
