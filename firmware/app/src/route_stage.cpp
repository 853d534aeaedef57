// SPDX-License-Identifier: MIT
#include "earshot/app/route_stage.hpp"

#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"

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
    clearanceM_ = clearanceM;
    index_ = 0;
    blockedS_ = 0.0f;
    nav::MapParams map = params_.map;
    map.clearanceM = clearanceM;
    if (map_.build(world_, from, goal, map) != nav::MapStatus::Ok) {
        status_ = RouteStatus::Unreachable;  // goal inside a margin (or bad input): no route
        return;
    }
    (void)planner_.begin(map_);
    status_ = RouteStatus::Planning;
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

void RouteStage::checkNextLeg(const Vec2f& position, const control::WaypointTracker& tracker) {
    if (legsChecked_ >= tracker.count() || legsChecked_ >= 32) {
        return;
    }
    if (legsChecked_ == 0) {
        legFrom_ = position;
    }
    const int k = legsChecked_++;
    const Vec2f& waypoint = tracker.waypoint(k);
    nav::MapParams map = params_.map;
    map.clearanceM = params_.fallbackClearanceM;
    const nav::MapStatus status = map_.build(world_, legFrom_, waypoint, map);
    if (status == nav::MapStatus::GoalBlocked || (status == nav::MapStatus::Ok && map_.separated())) {
        noRoute_ |= 1u << static_cast<unsigned>(k);
    } else {
        legFrom_ = waypoint;  // with "skip" the next leg starts from the last reachable waypoint
    }
}

RouteTarget RouteStage::update(const UnicycleState& state, control::WaypointTracker& tracker, bool escaping) {
    const Vec2f& waypoint = tracker.current();
    const bool last = tracker.index() + 1 >= tracker.count();
    if (!plan_) {
        return RouteTarget{waypoint, false, false};
    }
    const Vec2f p = state.position();
    if (!math::isFinite(p)) {
        return RouteTarget{waypoint, last, false};  // the filter brakes on bad input
    }
    if (status_ == RouteStatus::Unreachable && waypoint_ == tracker.index()) {
        return RouteTarget{p, false, true};  // stays stopped: the world does not change
    }
    if (legsChecked_ < tracker.count() && legsChecked_ < 32) {
        checkNextLeg(p, tracker);
        if (noRoute_ == 0u || params_.onUnreachable == OnUnreachable::Skip) {
            return RouteTarget{waypoint, last, false};  // meanwhile straight for it; the filter keeps it safe
        }
    }
    const bool stopForLater = params_.onUnreachable == OnUnreachable::Stop && noRoute_ != 0u;
    const bool noRouteHere = tracker.index() < 32 && (noRoute_ >> static_cast<unsigned>(tracker.index()) & 1u) != 0u;
    if (stopForLater || noRouteHere) {
        // "stop": the route as a whole cannot be done, so the robot stops now; "skip": this
        // waypoint is given up when it comes.
        waypoint_ = tracker.index();
        return giveUp(state, tracker);
    }
    // A new waypoint, or the end of an escape: plan from here.
    const bool escapeEnded = wasEscaping_ && !escaping;
    wasEscaping_ = escaping;
    if (waypoint_ != tracker.index()) {
        waypoint_ = tracker.index();
        startPlan(p, waypoint, params_.map.clearanceM);
    } else if (escapeEnded) {
        math::saturatingAdd(faults_.replans);
        startPlan(p, waypoint, params_.map.clearanceM);
    }
    if (status_ == RouteStatus::Planning) {
        const nav::PlanStatus s = planner_.step(params_.planWorkPerTick);
        if (s == nav::PlanStatus::Found) {
            status_ = RouteStatus::Following;
        } else if (s == nav::PlanStatus::Unreachable || s == nav::PlanStatus::Exhausted) {
            if (s == nav::PlanStatus::Exhausted) {
                math::saturatingAdd(faults_.exhausted);
            }
            if (clearanceM_ > params_.fallbackClearanceM) {
                startPlan(p, waypoint, params_.fallbackClearanceM);  // a narrower way, if any
            } else {
                status_ = RouteStatus::Unreachable;
            }
        }
    }
    if (status_ == RouteStatus::Unreachable) {
        return giveUp(state, tracker);
    }
    if (status_ == RouteStatus::Planning) {
        return RouteTarget{waypoint, last, false};  // meanwhile straight for it; the filter keeps it safe
    }

    // Following: pass the current point when it is near, and skip ahead while the point after
    // it is in clear view (never past one the robot could not drive to straight).
    const nav::Route& route = planner_.route();
    const int count = route.points.size();
    const float advance2 = params_.advanceRadiusM * params_.advanceRadiusM;
    for (int guard = 0; guard < nav::kMaxRoutePoints && index_ + 1 < count; ++guard) {
        const float d2 = (route.points[index_] - p).squaredNorm();
        const bool reached = d2 <= 0.25f * advance2;  // at the point: on to the next, seen or not
        const bool near = d2 <= advance2;
        if (!reached && !inView(p, route.points[index_ + 1], near ? 0.0f : 0.5f * clearanceM_)) break;
        ++index_;
    }
    if (index_ + 1 >= count && !route.complete) {
        // A cut-off route ends short of the waypoint: plan the rest from its end.
        if ((route.points[count - 1] - p).squaredNorm() <= advance2) {
            math::saturatingAdd(faults_.replans);
            startPlan(p, waypoint, clearanceM_);
            return RouteTarget{waypoint, last, false};
        }
    }
    const Vec2f& target = route.points[index_ < count ? index_ : count - 1];
    // Blocked, or stalled short of the target (the filter holds the robot at a barrier): after
    // blockedTimeS, plan again from here.
    const bool stalled = state.v < params_.stallSpeedMps && state.v > -params_.stallSpeedMps;
    blockedS_ = (wayBlocked(p, target) || stalled) ? blockedS_ + dtS_ : 0.0f;
    if (blockedS_ >= params_.blockedTimeS) {
        math::saturatingAdd(faults_.replans);
        startPlan(p, waypoint, params_.map.clearanceM);
        return RouteTarget{waypoint, last, false};
    }
    const bool final = last && index_ + 1 >= count && route.complete;
    return RouteTarget{target, final, false};
}

}  // namespace earshot::app
