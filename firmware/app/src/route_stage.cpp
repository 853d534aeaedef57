// SPDX-License-Identifier: MIT
#include "earshot/app/route_stage.hpp"

#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::app {
namespace {

/// The bounding box of a segment: a cheap first test before any distance to it.
struct Box {
    float loX, hiX, loY, hiY;
    [[nodiscard]] bool farFrom(const Vec2f& c, float r) const {
        return c.x() < loX - r || c.x() > hiX + r || c.y() < loY - r || c.y() > hiY + r;
    }
    [[nodiscard]] bool farFrom(const Vec2f& a, const Vec2f& b, float r) const {
        return (a.x() < loX - r && b.x() < loX - r) || (a.x() > hiX + r && b.x() > hiX + r) ||
               (a.y() < loY - r && b.y() < loY - r) || (a.y() > hiY + r && b.y() > hiY + r);
    }
};

Box boxOf(const Vec2f& p, const Vec2f& q) {
    return Box{p.x() < q.x() ? p.x() : q.x(), p.x() < q.x() ? q.x() : p.x(), p.y() < q.y() ? p.y() : q.y(),
               p.y() < q.y() ? q.y() : p.y()};
}

}  // namespace

RouteStage::RouteStage(bool plan, const RouteParams& params, ControlPeriod period, const safety::Obstacle* obstacles,
                       int obstacleCount, const safety::Wall* walls, int wallCount)
    : plan_(plan),
      params_(params),
      dtS_(period.seconds()),
      status_(plan ? RouteStatus::Planning : RouteStatus::Direct) {
    for (int i = 0; i < obstacleCount; ++i) {
        if (!world_.obstacles.push(obstacles[i])) {
            math::saturatingAdd(faults_.obstaclesIgnored);  // counted once: the world never changes
            break;
        }
    }
    for (int i = 0; i < wallCount; ++i) {
        (void)world_.walls.push(walls[i]);
    }
}

void RouteStage::startPlan(const Vec2f& from, const Vec2f& goal, float clearanceM) {
    clearanceM_ = clearanceM;  // the route being replaced, if any, is followed meanwhile
    blockedS_ = 0.0f;
    prepareJob(from, goal, clearanceM);
    status_ = RouteStatus::Planning;  // the map is built, then searched, over the next ticks
}

void RouteStage::prepareJob(const Vec2f& from, const Vec2f& goal, float clearanceM) {
    jobFrom_ = from;
    jobGoal_ = goal;
    jobClearanceM_ = clearanceM;
    jobBegun_ = false;
    straightTried_ = false;
    searching_ = false;
}

nav::PlanStatus RouteStage::planSome(int& budget) {
    // Each part runs only when the tick's budget still holds its cost.
    if (!jobBegun_) {
        if (budget < kMapBeginWork) return nav::PlanStatus::Searching;
        budget -= kMapBeginWork;
        jobBegun_ = true;
        nav::MapParams map = params_.map;
        map.clearanceM = jobClearanceM_;
        if (map_.begin(world_, jobFrom_, jobGoal_, map, nav::MapScope::Full) != nav::MapStatus::Ok) {
            return nav::PlanStatus::Unreachable;  // goal inside a margin (or bad input): no route
        }
    }
    if (!straightTried_) {
        if (budget < kStraightWork) return nav::PlanStatus::Searching;
        budget -= kStraightWork;
        straightTried_ = true;  // the shapes alone answer a goal in view
        if (planner_.straight(map_)) return nav::PlanStatus::Found;
    }
    if (!map_.ready()) {
        if (budget <= 0) return nav::PlanStatus::Searching;
        budget -= map_.buildSome(budget);
        if (!map_.ready()) return nav::PlanStatus::Searching;
    }
    if (!searching_) {
        if (budget < kPlannerBeginWork) return nav::PlanStatus::Searching;
        budget -= kPlannerBeginWork;
        searching_ = true;
        const nav::PlanStatus s = planner_.begin(map_);
        if (s != nav::PlanStatus::Searching) return s;
    }
    if (budget <= 0) return nav::PlanStatus::Searching;
    const nav::PlanStatus s = planner_.step(budget);
    budget = 0;
    return s;
}

bool RouteStage::wayBlocked(const Vec2f& from, const Vec2f& to) const {
    // At the full margins without the planning clearance: a robot that follows its route
    // keeps this clear; one pushed off it by the filter may not. A robot already within a
    // margin is blocked when the way leads deeper than it is (by more than kDeeperM).
    constexpr float kDeeperM = 0.01f;
    const Box box = boxOf(from, to);
    for (const safety::Obstacle& o : world_.obstacles) {
        const float margin = o.radiusM + o.dBaseM;
        if (box.farFrom(o.center, margin)) continue;  // most obstacles are nowhere near the way
        const float here = (from - o.center).norm();
        const float limit = here < margin ? here - kDeeperM : margin;
        if (nav::pointSegmentDistance(o.center, from, to) < limit) {
            return true;
        }
    }
    for (const safety::Wall& w : world_.walls) {
        if (box.farFrom(w.a, w.b, w.clearanceM)) continue;
        const float here = nav::pointSegmentDistance(from, w.a, w.b);
        const float limit = here < w.clearanceM ? here - kDeeperM : w.clearanceM;
        if (nav::segmentSegmentDistance(from, to, w.a, w.b) < limit) {
            return true;
        }
    }
    return false;
}

bool RouteStage::inView(const Vec2f& from, const Vec2f& to, float c) const {
    // In view: the straight way keeps clearance c beyond every full margin (shapes the robot is
    // already within count from where it is).
    const Box box = boxOf(from, to);
    for (const safety::Obstacle& o : world_.obstacles) {
        const float margin = o.radiusM + o.dBaseM + c;
        if (box.farFrom(o.center, margin)) continue;
        const float here = (from - o.center).norm();
        if (nav::pointSegmentDistance(o.center, from, to) < (here < margin ? here : margin)) return false;
    }
    for (const safety::Wall& w : world_.walls) {
        const float margin = w.clearanceM + c;
        if (box.farFrom(w.a, w.b, margin)) continue;
        const float here = nav::pointSegmentDistance(from, w.a, w.b);
        if (nav::segmentSegmentDistance(from, to, w.a, w.b) < (here < margin ? here : margin)) return false;
    }
    return true;
}

RouteTarget RouteStage::giveUp(const UnicycleState& state, control::WaypointTracker& tracker) {
    math::saturatingAdd(faults_.unreachable);
    if (params_.onUnreachable == OnUnreachable::Skip && tracker.index() + 1 < tracker.count()) {
        tracker.skip();
        ++skipped_;
        waypoint_ = -1;  // plan for the next one on the next tick
        status_ = RouteStatus::Planning;
        return RouteTarget{state.position(), false, true};
    }
    if (params_.onUnreachable == OnUnreachable::Skip) {
        ++skipped_;
    }
    status_ = RouteStatus::Unreachable;
    return RouteTarget{state.position(), false, true};
}

void RouteStage::checkNextLeg(const control::WaypointTracker& tracker, int& budget) {
    if (legsChecked_ >= tracker.count() || legsChecked_ >= 32) {
        return;
    }
    const int k = legsChecked_;
    const Vec2f& waypoint = tracker.waypoint(k);
    if (!legBuilding_) {
        if (budget < kMapBeginWork) return;
        budget -= kMapBeginWork;
        nav::MapParams map = params_.map;
        map.clearanceM = params_.fallbackClearanceM;
        const nav::MapStatus status = map_.begin(world_, legFrom_, waypoint, map, nav::MapScope::SeparationOnly);
        if (status != nav::MapStatus::Ok) {
            if (status == nav::MapStatus::GoalBlocked) {
                noRoute_ |= 1u << static_cast<unsigned>(k);
            } else {
                legFrom_ = waypoint;  // bad input: left to the filter, which brakes on it
            }
            ++legsChecked_;
            return;
        }
        legBuilding_ = true;
    }
    if (budget > 0) {
        budget -= map_.buildSome(budget);
    }
    if (!map_.ready()) return;
    legBuilding_ = false;
    ++legsChecked_;
    if (map_.separated()) {
        noRoute_ |= 1u << static_cast<unsigned>(k);
    } else {
        legFrom_ = waypoint;  // with "skip" the next leg starts from the last reachable waypoint
    }
}

RouteTarget RouteStage::hold(const UnicycleState& state) {
    // While a plan is being made the robot slows to a crawl on its heading: a target 1 cm
    // ahead, arrived at to a stop. It neither drives blind into clutter nor turns.
    const math::SinCos h = math::sinCos(state.theta);
    return RouteTarget{state.position() + Vec2f(h.cos, h.sin) * 0.01f, true, false, true};
}

void RouteStage::follow(const nav::Route& route) {
    route_ = route;
    routeFor_ = waypoint_;
    index_ = 0;
    blockedS_ = 0.0f;
    status_ = RouteStatus::Following;
}

void RouteStage::workWhileFollowing(const control::WaypointTracker& tracker, int budget) {
    // The map and the planner are free: first the legs still to check, then the next leg's
    // route, so that it is ready when the robot gets to this waypoint.
    if (legsChecked_ < tracker.count() && legsChecked_ < 32) {
        checkNextLeg(tracker, budget);
        return;
    }
    const int next = tracker.index() + 1;
    const bool known = next < 32 && ((noRoute_ >> static_cast<unsigned>(next)) & 1u) != 0u;
    if (budget <= 0 || next >= tracker.count() || nextFor_ == next || known) {
        return;
    }
    if (nextPlanning_ != next) {
        nextPlanning_ = next;
        nextClearanceM_ = params_.map.clearanceM;
        prepareJob(tracker.current(), tracker.waypoint(next), nextClearanceM_);
    }
    const nav::PlanStatus s = planSome(budget);
    if (s == nav::PlanStatus::Found) {
        next_ = planner_.route();
        nextFor_ = next;
        nextReady_ = true;
    } else if (s != nav::PlanStatus::Searching) {
        if (nextClearanceM_ > params_.fallbackClearanceM) {
            nextClearanceM_ = params_.fallbackClearanceM;
            prepareJob(tracker.current(), tracker.waypoint(next), nextClearanceM_);
        } else {
            nextFor_ = next;  // none ahead: the waypoint is planned again, and given up, when it comes
            nextReady_ = false;
        }
    }
}

void RouteStage::takeMap() {
    // A plan for the current waypoint needs the map: work ahead on it starts over later.
    legBuilding_ = false;
    if (!nextReady_) {
        nextPlanning_ = -1;
        nextFor_ = -1;
    }
}

void RouteStage::work(const control::WaypointTracker& tracker, int unitsLeft) {
    if (!plan_) {
        return;
    }
    // In the planner's units. A busy tick may leave too little for the next step; after
    // kMaxStarvedTicks ticks without progress, that step runs anyway (its largest is
    // PlanningMap::begin), so that a plan always gets on.
    const int left = unitsLeft - (followedThisTick_ ? kFollowWork : 0);
    int budget = left > 0 ? left * kTickUnitInsns / kPlanUnitInsns : 0;
    const bool pending = status_ == RouteStatus::Planning || (routeFor_ < 0 && legsChecked_ < tracker.count());
    if (starvedTicks_ >= kMaxStarvedTicks) {
        budget = budget > kMapBeginWork ? budget : kMapBeginWork;
    }
    followedThisTick_ = false;
    const int given = budget;
    workSome(tracker, budget);
    starvedTicks_ = pending && budget == given ? starvedTicks_ + 1 : 0;
}

void RouteStage::workSome(const control::WaypointTracker& tracker, int& budget) {
    // Before the first route, every leg is checked for a route at all (the robot holds): a
    // waypoint with none is known within a few ticks of the start, at any tick rate.
    if (routeFor_ < 0 && legsChecked_ < tracker.count() && legsChecked_ < 32) {
        checkNextLeg(tracker, budget);
        return;
    }
    if (waypoint_ != tracker.index()) {
        return;  // update() has not taken this waypoint up yet
    }
    if (status_ == RouteStatus::Planning) {
        const nav::PlanStatus s = planSome(budget);
        if (s == nav::PlanStatus::Found) {
            follow(planner_.route());
            if (legsChecked_ == tracker.index() && !legBuilding_ && legsChecked_ < 32) {
                legFrom_ = tracker.current();  // this leg has a route: no need to check it
                ++legsChecked_;
            }
        } else if (s == nav::PlanStatus::Unreachable || s == nav::PlanStatus::Exhausted) {
            if (s == nav::PlanStatus::Exhausted) {
                math::saturatingAdd(faults_.exhausted);
            }
            if (clearanceM_ > params_.fallbackClearanceM) {
                startPlan(position_, tracker.current(), params_.fallbackClearanceM);  // a narrower way, if any
            } else {
                status_ = RouteStatus::Unreachable;
                giveUpPending_ = true;
            }
        }
    } else if (status_ == RouteStatus::Following) {
        workWhileFollowing(tracker, budget);
    }
}

RouteTarget RouteStage::update(const UnicycleState& state, control::WaypointTracker& tracker, bool escaping) {
    const Vec2f& waypoint = tracker.current();
    const bool last = tracker.index() + 1 >= tracker.count();
    followedThisTick_ = false;
    if (!plan_) {
        return RouteTarget{waypoint, false, false};
    }
    const Vec2f p = state.position();
    if (!math::isFinite(p)) {
        return RouteTarget{waypoint, last, false};  // the filter brakes on bad input
    }
    position_ = p;
    if (giveUpPending_) {
        giveUpPending_ = false;
        if (waypoint_ == tracker.index()) {
            return giveUp(state, tracker);
        }
    }
    if (status_ == RouteStatus::Unreachable && waypoint_ == tracker.index()) {
        return RouteTarget{p, false, true};  // stays stopped: the world does not change
    }
    if (legsChecked_ == 0 && !legBuilding_) {
        legFrom_ = p;  // the first leg starts where the robot is
    }
    if (routeFor_ < 0 && legsChecked_ < tracker.count() && legsChecked_ < 32) {
        return hold(state);  // the legs are checked first (work())
    }
    const bool stopForLater = params_.onUnreachable == OnUnreachable::Stop && noRoute_ != 0u;
    const bool noRouteHere = tracker.index() < 32 && (noRoute_ >> static_cast<unsigned>(tracker.index()) & 1u) != 0u;
    if (stopForLater || noRouteHere) {
        // "stop": the route as a whole cannot be done, so the robot stops now; "skip": this
        // waypoint is given up when it comes.
        waypoint_ = tracker.index();
        return giveUp(state, tracker);
    }
    const float thetaBefore = lastTheta_;
    lastTheta_ = state.theta;
    // A new waypoint (its route may be ready), or the end of an escape: plan from here.
    const bool escapeEnded = wasEscaping_ && !escaping;
    wasEscaping_ = escaping;
    if (waypoint_ != tracker.index()) {
        waypoint_ = tracker.index();
        if (nextReady_ && nextFor_ == waypoint_) {
            nextReady_ = false;
            clearanceM_ = nextClearanceM_;
            follow(next_);
        } else {
            takeMap();
            startPlan(p, waypoint, params_.map.clearanceM);
        }
    } else if (escapeEnded) {
        math::saturatingAdd(faults_.replans);
        takeMap();
        startPlan(p, waypoint, params_.map.clearanceM);
    }
    if (status_ == RouteStatus::Unreachable) {
        return giveUp(state, tracker);
    }
    const bool replanning = status_ == RouteStatus::Planning;
    if (replanning && routeFor_ != waypoint_) {
        return hold(state);  // nothing to follow yet
    }
    // Following (while a re-plan is made too, the route it replaces).
    followedThisTick_ = true;

    // Following: pass the current point when it is near, and skip ahead while the point after
    // it is in clear view (never past one the robot could not drive to straight).
    const nav::Route& route = route_;
    const int count = route.points.size();
    const float advance2 = params_.advanceRadiusM * params_.advanceRadiusM;
    // At most kViewChecks sight tests a tick (each costs about a filter row; a route point
    // further on is passed in the next ticks).
    int views = 0;
    for (int guard = 0; guard < nav::kMaxRoutePoints && index_ + 1 < count; ++guard) {
        const float d2 = (route.points[index_] - p).squaredNorm();
        const bool reached = d2 <= 0.25f * advance2;  // at the point: on to the next, seen or not
        const bool near = d2 <= advance2;
        if (!reached) {
            if (views++ >= kViewChecks || !inView(p, route.points[index_ + 1], near ? 0.0f : 0.5f * clearanceM_)) break;
        }
        ++index_;
    }
    if (index_ + 1 >= count && !route.complete && !replanning) {
        // A cut-off route ends short of the waypoint: plan the rest from its end.
        if ((route.points[count - 1] - p).squaredNorm() <= advance2) {
            math::saturatingAdd(faults_.replans);
            takeMap();
            startPlan(p, waypoint, clearanceM_);
            return hold(state);
        }
    }
    const Vec2f& target = route.points[index_ < count ? index_ : count - 1];
    // Blocked, or stalled short of the target (the filter holds the robot at a barrier): after
    // blockedTimeS, plan again from here.
    // Turning in place is not stalling (the scheduled law turns on the spot toward a point
    // behind it, for several seconds at a low omega_max).
    const float turnRate = math::wrapAngle(state.theta - thetaBefore) / dtS_;
    const bool stalled = state.v < params_.stallSpeedMps && state.v > -params_.stallSpeedMps &&
                         turnRate < kStallTurnRate && turnRate > -kStallTurnRate;
    blockedS_ = (wayBlocked(p, target) || stalled) ? blockedS_ + dtS_ : 0.0f;
    if (blockedS_ >= params_.blockedTimeS && !replanning) {
        math::saturatingAdd(faults_.replans);
        takeMap();
        startPlan(p, waypoint, params_.map.clearanceM);
        return hold(state);
    }
    const bool final = last && index_ + 1 >= count && route.complete;
    return RouteTarget{target, final, false};
}

}  // namespace earshot::app
