// SPDX-License-Identifier: MIT
// RouteStage with an ideal follower (the robot moves straight for the stage's target at a fixed
// speed, no filter): an enclosed waypoint is Unreachable within a few ticks and the robot stops
// ("stop") or goes on to the next waypoint ("skip"); on a reachable site with a wall and a
// doorway it follows the planned route's points in order, never aims through a wall, and
// reaches every waypoint; re-plans and ignored obstacles are counted.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "earshot/app/route_stage.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace app = earshot::app;
namespace safety = earshot::safety;
namespace control = earshot::control;

namespace {

constexpr float kDt = 0.1f;
constexpr float kSpeed = 0.5f;
/// What a tick's filter leaves the route stage (a busy filter's tick).
constexpr int kUnitsLeft = 80;

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

/// Whether segments p-q and a-b cross (proper crossing or touching), in double.
bool crosses(const Vec2f& p, const Vec2f& q, const Vec2f& a, const Vec2f& b) {
    const double d1 = cross(b.x() - a.x(), b.y() - a.y(), p.x() - a.x(), p.y() - a.y());
    const double d2 = cross(b.x() - a.x(), b.y() - a.y(), q.x() - a.x(), q.y() - a.y());
    const double d3 = cross(q.x() - p.x(), q.y() - p.y(), a.x() - p.x(), a.y() - p.y());
    const double d4 = cross(q.x() - p.x(), q.y() - p.y(), b.x() - p.x(), b.y() - p.y());
    return d1 * d2 <= 0.0 && d3 * d4 <= 0.0;
}

std::vector<safety::Obstacle> ringAround(const Vec2f& c) {
    std::vector<safety::Obstacle> ring;
    for (int k = 0; k < 12; ++k) {  // centres 0.78 m apart, keep-outs 0.4 m + clearance: closed
        const float a = 0.5235988f * static_cast<float>(k);
        ring.push_back(safety::Obstacle{c + 1.5f * Vec2f(std::cos(a), std::sin(a)), 0.3f, 0.1f});
    }
    return ring;
}

/// The ideal follower: straight for the target at kSpeed, stopped when told to brake.
struct Follower {
    UnicycleState state{};
    void step(const app::RouteTarget& t) {
        if (t.unreachable) {
            state.v = 0.0f;
            return;
        }
        const Vec2f d = t.point - state.position();
        const float l = d.norm();
        const float s = std::fmin(l, kSpeed * kDt);
        if (l > 1e-6f) {
            state.x += d.x() / l * s;
            state.y += d.y() / l * s;
            state.theta = std::atan2(d.y(), d.x());
        }
        state.v = s / kDt;
    }
};

}  // namespace

TEST_CASE("route stage: an enclosed goal is Unreachable within a few ticks and the robot stops") {
    const std::vector<safety::Obstacle> ring = ringAround(Vec2f(6.0f, 6.0f));
    app::RouteParams params;
    params.onUnreachable = app::OnUnreachable::Stop;
    for (const int count : {1, 2}) {  // the enclosed waypoint first, or after a reachable one
        app::RouteStage stage(true, params, earshot::ControlPeriod(100000), ring.data(), static_cast<int>(ring.size()),
                              nullptr, 0);
        const Vec2f waypoints[2] = {count == 1 ? Vec2f(6.1f, 5.9f) : Vec2f(2.0f, 8.0f), Vec2f(6.1f, 5.9f)};
        control::WaypointTracker tracker;
        REQUIRE(tracker.load(waypoints, count, 0.25f) == count);
        Follower robot;
        robot.state = UnicycleState{1.0f, 1.0f, 0.0f, 0.0f};
        int firstUnreachable = -1;
        for (int tick = 0; tick < 50; ++tick) {
            (void)tracker.update(robot.state.position());
            const app::RouteTarget t = stage.update(robot.state, tracker, false);
            stage.work(tracker, kUnitsLeft);
            if (t.unreachable && firstUnreachable < 0) firstUnreachable = tick;
            if (firstUnreachable >= 0) {
                CHECK(t.unreachable);  // and stays so: the world does not change
                CHECK(stage.status() == app::RouteStatus::Unreachable);
            }
            robot.step(t);
        }
        CAPTURE(count);
        REQUIRE(firstUnreachable >= 0);
        // The shapes, then the separation test at both clearances, each within what a busy
        // filter leaves of a tick (kUnitsLeft): a handful of ticks.
        CHECK(firstUnreachable <= 8);
        CHECK(stage.faults().unreachable >= 1u);
        CHECK(stage.skipped() == 0);
        // Stopped where it was told (a few ticks of driving at most).
        CHECK((robot.state.position() - Vec2f(1.0f, 1.0f)).norm() <= 4 * kSpeed * kDt + 1e-5f);
    }
}

TEST_CASE("route stage: with skip, the enclosed middle waypoint is given up and the next one reached") {
    const std::vector<safety::Obstacle> ring = ringAround(Vec2f(6.0f, 6.0f));
    app::RouteParams params;
    params.onUnreachable = app::OnUnreachable::Skip;
    app::RouteStage stage(true, params, earshot::ControlPeriod(100000), ring.data(), static_cast<int>(ring.size()),
                          nullptr, 0);
    const Vec2f waypoints[3] = {Vec2f(2.0f, 9.0f), Vec2f(6.1f, 5.9f), Vec2f(10.0f, 2.0f)};
    control::WaypointTracker tracker;
    REQUIRE(tracker.load(waypoints, 3, 0.25f) == 3);
    Follower robot;
    robot.state = UnicycleState{1.0f, 1.0f, 0.0f, 0.0f};
    bool sawThird = false;
    bool plannedThird = false;
    int tick = 0;
    for (; tick < 3000 && !tracker.update(robot.state.position()); ++tick) {
        const app::RouteTarget t = stage.update(robot.state, tracker, false);
        stage.work(tracker, kUnitsLeft);
        if (tracker.index() == 2) {
            sawThird = true;
            plannedThird = plannedThird || stage.status() == app::RouteStatus::Following ||
                           stage.status() == app::RouteStatus::Planning;
            CHECK(stage.status() != app::RouteStatus::Unreachable);
        }
        // Never aims into the ring.
        CHECK((t.point - Vec2f(6.0f, 6.0f)).norm() > 1.5f);
        robot.step(t);
    }
    CHECK(tracker.done());
    CHECK(sawThird);
    CHECK(plannedThird);
    CHECK(stage.skipped() == 1);
    CHECK(stage.faults().unreachable == 1u);
    CHECK((robot.state.position() - waypoints[2]).norm() <= 0.25f);
    MESSAGE("skip: all waypoints done after " << tick << " ticks");
}

TEST_CASE("route stage: a reachable site with a wall and a doorway is followed point by point") {
    // A wall across the room at x = 5 with a 1 m doorway at y in [4, 5].
    const safety::Wall walls[2] = {safety::Wall{Vec2f(5.0f, 0.0f), Vec2f(5.0f, 4.0f), 0.15f},
                                   safety::Wall{Vec2f(5.0f, 5.0f), Vec2f(5.0f, 10.0f), 0.15f}};
    const safety::Obstacle obstacles[1] = {safety::Obstacle{Vec2f(7.5f, 6.0f), 0.4f, 0.2f}};
    app::RouteParams params;
    app::RouteStage stage(true, params, earshot::ControlPeriod(100000), obstacles, 1, walls, 2);
    const Vec2f waypoints[3] = {Vec2f(8.5f, 8.5f), Vec2f(8.5f, 2.0f), Vec2f(2.0f, 2.0f)};
    control::WaypointTracker tracker;
    REQUIRE(tracker.load(waypoints, 3, 0.25f) == 3);
    Follower robot;
    robot.state = UnicycleState{2.0f, 8.5f, 0.0f, 0.0f};
    int following = 0;
    int lastWaypoint = -1;
    int lastIndex = 0;
    std::uint32_t lastReplans = 0;
    bool done = false;
    int tick = 0;
    for (; tick < 4000; ++tick) {
        if (tracker.update(robot.state.position())) {
            done = true;
            break;
        }
        const Vec2f before = robot.state.position();
        const app::RouteTarget t = stage.update(robot.state, tracker, false);
        CHECK_FALSE(t.unreachable);
        if (stage.status() == app::RouteStatus::Following) {
            ++following;
            // The target is the route's current point, and the points are taken in order.
            const earshot::nav::Route& route = stage.route();
            REQUIRE(stage.routeIndex() < route.points.size());
            CHECK(t.point == route.points[stage.routeIndex()]);
            if (tracker.index() == lastWaypoint && stage.faults().replans == lastReplans) {
                CHECK(stage.routeIndex() >= lastIndex);
            }
            lastWaypoint = tracker.index();
            lastIndex = stage.routeIndex();
            lastReplans = stage.faults().replans;
            // Never a point behind a wall: the way to the target crosses none.
            for (const safety::Wall& w : walls) {
                CHECK_FALSE(crosses(before, t.point, w.a, w.b));
            }
        }
        stage.work(tracker, kUnitsLeft);  // a plan found here is followed from the next tick
        robot.step(t);
        for (const safety::Wall& w : walls) {
            CHECK_FALSE(crosses(before, robot.state.position(), w.a, w.b));
        }
    }
    CHECK(done);
    CHECK(following > 100);
    CHECK(stage.faults().unreachable == 0u);
    CHECK(stage.faults().exhausted == 0u);
    MESSAGE("doorway site: done after " << tick << " ticks, " << following << " following, " << stage.faults().replans
                                        << " re-plans");
}

TEST_CASE("route stage: re-plans after an escape, counts obstacles it cannot hold, and is direct without planning") {
    std::vector<safety::Obstacle> many;
    for (int k = 0; k <= safety::kMaxObstacles; ++k) {
        many.push_back(safety::Obstacle{Vec2f(3.0f + 0.01f * static_cast<float>(k), 20.0f), 0.2f, 0.0f});
    }
    app::RouteParams params;
    app::RouteStage stage(true, params, earshot::ControlPeriod(100000), many.data(), static_cast<int>(many.size()),
                          nullptr, 0);
    CHECK(stage.faults().obstaclesIgnored == 1u);
    const Vec2f goal(8.0f, 2.0f);
    control::WaypointTracker tracker;
    REQUIRE(tracker.load(&goal, 1, 0.25f) == 1);
    const UnicycleState s{1.0f, 2.0f, 0.3f, 0.0f};
    for (int tick = 0; tick < 20 && stage.status() != app::RouteStatus::Following; ++tick) {
        (void)stage.update(s, tracker, false);  // the leg check, then the plan
        stage.work(tracker, kUnitsLeft);
    }
    REQUIRE(stage.status() == app::RouteStatus::Following);
    CHECK(stage.faults().replans == 0u);
    (void)stage.update(s, tracker, true);  // the resolver escapes...
    CHECK(stage.faults().replans == 0u);
    (void)stage.update(s, tracker, false);  // ...and the end of the escape re-plans
    CHECK(stage.faults().replans == 1u);

    app::RouteStage direct(false, params, earshot::ControlPeriod(100000), many.data(), 4, nullptr, 0);
    const app::RouteTarget t = direct.update(s, tracker, false);
    CHECK(direct.status() == app::RouteStatus::Direct);
    CHECK(t.point == goal);
    CHECK_FALSE(t.unreachable);
}
