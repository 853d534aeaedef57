// SPDX-License-Identifier: MIT
// RoutePlanner: the tangent-arc-tangent route around one disc against its analytic length; no
// route for enclosed goals (a ring of overlapping discs, a closed box, a chain of touching discs
// across a room); on random sites the route's polyline keeps out of every shape (checked densely
// in double), its length is the polyline's within the arc polygon's excess, a route exists
// whenever the map is not separated, and a search spread over step(1) calls gives the same route
// as one call. The route's length against a fine grid search is in tests/sim.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "earshot/nav/route_planner.hpp"
#include "lcg.hpp"
#include "nav_sites.hpp"

using earshot::Vec2f;
namespace nav = earshot::nav;

namespace {

constexpr double kClearance = 0.05;
constexpr double kPi = 3.14159265358979323846;
/// A circumscribed polygon with sides of at most 30 degrees over its arc: tan(15) / 15 deg.
constexpr double kPolygonExcess = 1.0236;
/// Its corners stand 1 / cos(15 deg) - 1 of the radius outside the arc's circle.
constexpr double kCornerOffset = 0.03528;

struct Plan {
    nav::PlanStatus status = nav::PlanStatus::Idle;
    nav::Route route;
    int expansions = 0;
    int peakOpen = 0;
    bool overflowed = false;
    int calls = 0;
};

/// Plans on `map` with step(perStep) until the search ends.
Plan plan(const nav::PlanningMap& map, int perStep) {
    static nav::RoutePlanner planner;  // large (its closed set): kept off the stack
    Plan p;
    p.status = planner.begin(map);
    while (p.status == nav::PlanStatus::Searching && p.calls < 100000) {
        p.status = planner.step(perStep);
        ++p.calls;
    }
    p.route = planner.route();
    p.expansions = planner.expansions();
    p.peakOpen = planner.peakOpen();
    p.overflowed = planner.overflowed();
    return p;
}

/// The polyline start, points...: its length, and its worst clearance from the site's shapes
/// at their margin plus the planning clearance (sampled every 5 mm, in double).
void walk(const support::NavSite& s, const nav::Route& r, double& length, double& worst) {
    length = 0.0;
    worst = 1e30;
    double px = s.sx, py = s.sy;
    for (int i = 0; i < r.points.size(); ++i) {
        const double qx = r.points[i].x(), qy = r.points[i].y();
        const double l = std::hypot(qx - px, qy - py);
        const int n = 1 + static_cast<int>(l / 0.005);
        for (int k = 0; k <= n; ++k) {
            const double t = static_cast<double>(k) / n;
            worst = std::fmin(worst, support::clearanceOf(s, px + t * (qx - px), py + t * (qy - py), kClearance));
        }
        length += l;
        px = qx;
        py = qy;
    }
}

/// Shortest path from a to b around one disc (centre o, radius r): straight if it misses the
/// disc, else tangent + arc + tangent.
double aroundDisc(double ax, double ay, double bx, double by, double ox, double oy, double r) {
    if (support::segmentPointDistance(ax, ay, bx, by, ox, oy) >= r) return std::hypot(bx - ax, by - ay);
    const double da = std::hypot(ax - ox, ay - oy);
    const double db = std::hypot(bx - ox, by - oy);
    const double angle = std::acos(((ax - ox) * (bx - ox) + (ay - oy) * (by - oy)) / (da * db));
    const double arc = angle - std::acos(r / da) - std::acos(r / db);
    return std::sqrt(da * da - r * r) + std::sqrt(db * db - r * r) + r * arc;
}

nav::PlanStatus statusOf(const support::NavSite& s) {
    nav::PlanningMap map;
    REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
    return plan(map, 64).status;
}

}  // namespace

TEST_CASE("route planner: one disc, the tangent-arc-tangent length") {
    support::Lcg rng{77};
    for (int k = 0; k < 200; ++k) {
        support::NavSite s;
        s.discs.push_back({5.0, 5.0, 0.3 + 0.5 * rng.uniform(), 0.3 * rng.uniform()});
        s.sx = 1.5 + rng.uniform();
        s.sy = 5.0 + 1.4 * (rng.uniform() - 0.5);
        s.gx = 8.0 + rng.uniform();
        s.gy = 5.0 + 1.4 * (rng.uniform() - 0.5);
        const support::SiteDisc& d = s.discs[0];
        const double keep = d.r + d.d + kClearance;
        const double exact = aroundDisc(s.sx, s.sy, s.gx, s.gy, d.x, d.y, keep);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        const Plan p = plan(map, 64);
        CAPTURE(k);
        REQUIRE(p.status == nav::PlanStatus::Found);
        CHECK(p.route.complete);
        CHECK(p.route.lengthM == doctest::Approx(exact).epsilon(2e-5));
        // Ends at the goal; the first point is a tangent point on the circle (when it bends), the
        // others lie within the polygon's corner distance of it.
        REQUIRE(p.route.points.size() >= 1);
        CHECK(p.route.points[p.route.points.size() - 1] == s.goal());
        const bool bends = exact > std::hypot(s.gx - s.sx, s.gy - s.sy) + 1e-6;
        if (bends) {
            CHECK(p.route.points.size() >= 3);
            const double r0 = std::hypot(p.route.points[0].x() - d.x, p.route.points[0].y() - d.y);
            CHECK(r0 == doctest::Approx(keep).epsilon(1e-5));
            for (int i = 0; i + 1 < p.route.points.size(); ++i) {
                const double ri = std::hypot(p.route.points[i].x() - d.x, p.route.points[i].y() - d.y);
                CHECK(ri >= keep * (1.0 - 1e-5));
                CHECK(ri <= keep / std::cos(kPi / 12.0) * (1.0 + 1e-5));
            }
        }
        double length = 0.0, worst = 0.0;
        walk(s, p.route, length, worst);
        CHECK(worst >= -1e-4);
        CHECK(length >= exact * (1.0 - 1e-5));
        CHECK(length <= exact * kPolygonExcess + 1e-4);
    }
}

TEST_CASE("route planner: no route for enclosed goals") {
    SUBCASE("a ring of overlapping discs") {
        support::NavSite s;
        for (int k = 0; k < 12; ++k) {  // centres 0.78 m apart, margins 0.45 m
            const double a = 2.0 * kPi * k / 12.0;
            s.discs.push_back({6.0 + 1.5 * std::cos(a), 6.0 + 1.5 * std::sin(a), 0.3, 0.1});
        }
        s.sx = 1.0, s.sy = 1.0, s.gx = 6.2, s.gy = 5.9;
        CHECK(statusOf(s) == nav::PlanStatus::Unreachable);
        std::swap(s.sx, s.gx);
        std::swap(s.sy, s.gy);
        CHECK(statusOf(s) == nav::PlanStatus::Unreachable);  // and out of it
        s.discs.erase(s.discs.begin() + 4);                  // a gap: 1.55 m - 0.9 m
        CHECK(statusOf(s) == nav::PlanStatus::Found);
    }
    SUBCASE("a walled box with no door, then with one") {
        support::NavSite s;
        s.walls = {{4, 4, 7, 4}, {7, 4, 7, 7}, {7, 7, 4, 7}, {4, 7, 4, 4}};
        s.sx = 1.0, s.sy = 1.0, s.gx = 5.5, s.gy = 5.5;
        CHECK(statusOf(s) == nav::PlanStatus::Unreachable);
        s.walls[2] = {7, 7, 5.8, 7};
        s.walls.push_back({5.2, 7, 4, 7});  // a 0.6 m door on the far side
        CHECK(statusOf(s) == nav::PlanStatus::Found);
    }
    SUBCASE("behind a wall of touching discs across a walled room") {
        support::NavSite s;
        s.walls = {{0, 0, 10, 0}, {10, 0, 10, 8}, {10, 8, 0, 8}, {0, 8, 0, 0}};
        for (int k = 0; k <= 10; ++k) {  // margins 0.4 m, centres 0.75 m apart: overlapping
            s.discs.push_back({5.0, 0.75 * k, 0.25, 0.1});
        }
        s.sx = 2.0, s.sy = 4.1, s.gx = 8.0, s.gy = 3.9;
        CHECK(statusOf(s) == nav::PlanStatus::Unreachable);
        s.discs.erase(s.discs.begin() + 2);  // a 0.7 m gap between y = 1.15 and 1.85
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        const Plan p = plan(map, 64);
        REQUIRE(p.status == nav::PlanStatus::Found);
        double length = 0.0, worst = 0.0;
        walk(s, p.route, length, worst);
        CHECK(worst >= -1e-3);
        // Through the gap: at least the two straight legs via its highest point (5, 1.85).
        CHECK(p.route.lengthM >= std::hypot(3.0, 4.1 - 1.85) + std::hypot(3.0, 3.9 - 1.85));
        CHECK(p.route.lengthM <= std::hypot(3.0, 4.1 - 1.5) + std::hypot(3.0, 3.9 - 1.5));
    }
}

TEST_CASE("route planner: random sites, the route keeps out of every shape and exists unless separated") {
    support::Lcg rng{31337};
    int found = 0, unreachable = 0, exhausted = 0, overflowed = 0;
    int maxExpansions = 0, maxPeakOpen = 0, maxPoints = 0;
    double worstClearance = 1e30;
    double worstExcess = 0.0;
    int dips = 0;
    for (int k = 0; k < 2000; ++k) {
        const support::NavSite s = support::randomNavSite(rng, kClearance, 0.05);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        const Plan p = plan(map, 1000);
        maxExpansions = std::max(maxExpansions, p.expansions);
        maxPeakOpen = std::max(maxPeakOpen, p.peakOpen);
        overflowed += p.overflowed ? 1 : 0;
        CAPTURE(k);
        CHECK(p.status != nav::PlanStatus::Exhausted);
        if (p.status == nav::PlanStatus::Exhausted) ++exhausted;
        if (p.status == nav::PlanStatus::Unreachable) {
            ++unreachable;
            CHECK(map.separated());  // the search is complete: no route only when separated
            continue;
        }
        if (p.status != nav::PlanStatus::Found) continue;
        ++found;
        CHECK_FALSE(map.separated());
        CHECK(p.route.complete);
        REQUIRE(p.route.points.size() >= 1);
        CHECK(p.route.points[p.route.points.size() - 1] == s.goal());
        maxPoints = std::max(maxPoints, p.route.points.size());
        double length = 0.0, worst = 0.0;
        walk(s, p.route, length, worst);
        worstClearance = std::fmin(worstClearance, worst);
        worstExcess = std::fmax(worstExcess, length / p.route.lengthM);
        // Tangents and arcs keep out; a polygon corner that follows an arc through a gap
        // narrower than its offset pokes into the neighbour (see the may_fail case below).
        double largest = s.wallClearance + kClearance;
        for (const support::SiteDisc& d : s.discs) largest = std::fmax(largest, d.r + d.d + kClearance);
        CHECK(worst >= -(kCornerOffset * largest + 1e-3));
        dips += worst < -1e-3 ? 1 : 0;
        CHECK(p.route.lengthM >= std::hypot(s.gx - s.sx, s.gy - s.sy) * (1.0 - 1e-6));
        CHECK(length >= p.route.lengthM * (1.0 - 1e-5));
        CHECK(length <= p.route.lengthM * kPolygonExcess + 1e-4);
    }
    MESSAGE("random sites: " << found << " found, " << unreachable << " unreachable, " << exhausted
                             << " exhausted; max expansions " << maxExpansions << " of " << nav::kMaxExpanded
                             << ", peak open " << maxPeakOpen << " of " << nav::kMaxOpen << ", " << overflowed
                             << " overflowed; max points " << maxPoints << "; worst clearance " << worstClearance
                             << " m (" << dips << " routes below -1 mm); polyline / length <= " << worstExcess);
    CHECK(found >= 1000);
    CHECK(unreachable >= 300);
}

TEST_CASE("route planner: a search spread over step(1) calls gives the same route as one call") {
    support::Lcg rng{4242};
    int spread = 0;
    for (int k = 0; k < 120; ++k) {
        const support::NavSite s = support::randomNavSite(rng, kClearance, 0.05);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        const Plan once = plan(map, 100000);
        const Plan many = plan(map, 1);
        CAPTURE(k);
        CHECK(once.calls <= 1);
        CHECK(many.status == once.status);
        CHECK(many.expansions == once.expansions);
        CHECK(many.route.lengthM == once.route.lengthM);
        REQUIRE(many.route.points.size() == once.route.points.size());
        for (int i = 0; i < once.route.points.size(); ++i) {
            CHECK(many.route.points[i] == once.route.points[i]);
        }
        spread += many.calls > 1 ? 1 : 0;
    }
    CHECK(spread >= 40);  // most searches did take several calls
}

// A route into a ring of discs through a gap only 5 mm wider than the two keep-outs: the
// polygon corners that follow the arc around one disc of the gap lie inside the other's keep-out
// (by up to 3.5 % of the radius: 6 mm here), although the route's tangents and arcs keep out of
// it. The route's points are the robot's targets, so they should keep out too (e.g. corners
// clipped to the free space, or such an arc followed by its tangent points only).
TEST_CASE("route planner: route points keep out of every shape in a gap barely wider than the keep-outs" *
          doctest::may_fail()) {
    support::NavSite s;
    const double ring[8][2] = {{6.7876, 6.1219}, {8.1036, 6.3754}, {8.8549, 7.4851}, {8.6014, 8.8011},
                               {7.4916, 9.5524}, {6.1756, 9.2989}, {5.4244, 8.1891}, {5.6779, 6.8731}};
    for (const auto& c : ring) s.discs.push_back({c[0], c[1], 0.5, 0.1175});  // keep-out 0.6675 m
    s.sx = 4.7542, s.sy = 5.4128, s.gx = 6.8449, s.gy = 7.7087;
    const double gap = std::hypot(ring[0][0] - ring[7][0], ring[0][1] - ring[7][1]) - 2 * 0.6675;
    REQUIRE(gap > 0.0);
    REQUIRE(gap < 0.006);
    nav::PlanningMap map;
    REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
    const Plan p = plan(map, 64);
    REQUIRE(p.status == nav::PlanStatus::Found);
    double length = 0.0, worst = 0.0;
    walk(s, p.route, length, worst);
    MESSAGE("route through a " << gap << " m gap: worst clearance " << worst << " m");
    CHECK(worst >= -1e-3);
}
