// SPDX-License-Identifier: MIT
// The grid oracle against geometry worked out by hand: straight lines in an empty room, the
// tangent-arc-tangent shortest path around one disc, enclosed goals, and gaps just narrower and
// just wider than the two margins.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "sim/grid_oracle.hpp"
#include "sim/rng.hpp"

namespace {

constexpr double kH = 0.05;
constexpr double kDirectionError = 1.0275;  // 1 / cos(atan(1/2) / 2), rounded up

sim::GridWorld room(double w, double h) {
    sim::GridWorld g;
    g.widthM = w;
    g.heightM = h;
    g.walls = {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
    g.wallClearanceM = 0.15;
    g.clearanceM = 0.05;
    g.cellM = kH;
    return g;
}

double polylineLength(const std::vector<sim::Point>& p) {
    double s = 0.0;
    for (std::size_t k = 1; k < p.size(); ++k) {
        s += std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
    }
    return s;
}

/// Closest approach of segment ab to point c.
double segmentToPoint(sim::Point a, sim::Point b, sim::Point c) {
    const double dx = b.x - a.x;
    const double dy = b.y - a.y;
    const double l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::fmax(0.0, std::fmin(1.0, ((c.x - a.x) * dx + (c.y - a.y) * dy) / l2)) : 0.0;
    return std::hypot(a.x + t * dx - c.x, a.y + t * dy - c.y);
}

/// Shortest path from a to b around a disc (centre o, radius r), a and b outside it: the straight
/// line if it misses the disc, else tangent + arc + tangent.
double aroundDisc(sim::Point a, sim::Point b, sim::Point o, double r) {
    if (segmentToPoint(a, b, o) >= r) {
        return std::hypot(b.x - a.x, b.y - a.y);
    }
    const double da = std::hypot(a.x - o.x, a.y - o.y);
    const double db = std::hypot(b.x - o.x, b.y - o.y);
    const double angle = std::acos(((a.x - o.x) * (b.x - o.x) + (a.y - o.y) * (b.y - o.y)) / (da * db));
    const double arc = angle - std::acos(r / da) - std::acos(r / db);
    return std::sqrt(da * da - r * r) + std::sqrt(db * db - r * r) + r * arc;
}

}  // namespace

TEST_CASE("grid oracle: empty room, straight lines within the direction error plus the snaps") {
    const sim::GridOracle oracle(room(12.0, 12.0));
    sim::Rng rng(7);
    for (int k = 0; k < 60; ++k) {
        const sim::Point a{rng.uniform(0.3, 11.7), rng.uniform(0.3, 11.7)};
        const sim::Point b{rng.uniform(0.3, 11.7), rng.uniform(0.3, 11.7)};
        const double d = std::hypot(b.x - a.x, b.y - a.y);
        double length = 0.0;
        std::vector<sim::Point> route;
        REQUIRE(oracle.route(a, b, length, &route));
        CHECK(length >= d - 1e-9);
        CHECK(length <= kDirectionError * d + 3 * kH);
        // The polyline runs from a to b, has the reported length and stays in free space.
        REQUIRE(route.size() >= 2);
        CHECK(route.front().x == a.x);
        CHECK(route.back().y == b.y);
        CHECK(polylineLength(route) == doctest::Approx(length).epsilon(1e-12));
        for (std::size_t i = 1; i + 1 < route.size(); ++i) {
            CHECK(oracle.isFreePoint(route[i]));
        }
    }
    // Axis-aligned and 45-degree runs are exact up to the snaps (both ends on cell centres here).
    double length = 0.0;
    REQUIRE(oracle.route({1.025, 1.025}, {9.025, 1.025}, length));
    CHECK(length == doctest::Approx(8.0).epsilon(1e-12));
    REQUIRE(oracle.route({1.025, 1.025}, {9.025, 9.025}, length));
    CHECK(length == doctest::Approx(8.0 * std::sqrt(2.0)).epsilon(1e-12));
    // A point in the wall band snaps only if a free cell is within 1.5 h.
    CHECK_FALSE(oracle.connected({0.05, 6.0}, {6.0, 6.0}));
}

TEST_CASE("grid oracle: one disc, against the tangent-arc-tangent shortest path") {
    sim::GridWorld world = room(8.0, 6.0);
    const sim::Point o{4.0, 3.0};
    world.obstacles.push_back({o, 0.6, 0.2});
    const double margin = 0.6 + 0.2 + world.clearanceM;
    const sim::GridOracle oracle(world);
    sim::Rng rng(3);
    for (int k = 0; k < 40; ++k) {
        const sim::Point a{rng.uniform(0.5, 2.0), rng.uniform(0.5, 5.5)};
        const sim::Point b{rng.uniform(6.0, 7.5), rng.uniform(0.5, 5.5)};
        const double exact = aroundDisc(a, b, o, margin);
        double length = 0.0;
        std::vector<sim::Point> route;
        REQUIRE(oracle.route(a, b, length, &route));
        CHECK(length >= 0.99 * exact);
        CHECK(length <= kDirectionError * exact + 3 * kH);
        // Every move keeps out of the disc up to a knight move's sagitta, 5 h^2 / (8 R).
        for (std::size_t i = 1; i < route.size(); ++i) {
            CHECK(segmentToPoint(route[i - 1], route[i], o) >= margin - 5 * kH * kH / (8 * margin) - 1e-9);
        }
    }
    // Straight through the centre: a detour of the analytic length, within the bound.
    double length = 0.0;
    REQUIRE(oracle.route({1.0, 3.0}, {7.0, 3.0}, length));
    const double exact = aroundDisc({1.0, 3.0}, {7.0, 3.0}, o, margin);
    CHECK(exact > 6.2);
    CHECK(length >= exact - 1e-9);
    CHECK(length <= kDirectionError * exact + 3 * kH);
}

TEST_CASE("grid oracle: a goal enclosed by overlapping discs or by walls has no route") {
    SUBCASE("ring of discs") {
        sim::GridWorld world = room(10.0, 10.0);
        const sim::Point goal{5.0, 5.0};
        for (int k = 0; k < 12; ++k) {  // ring radius 2: neighbours 1.04 m apart, margins 0.55 m each
            const double a = 2.0 * M_PI * k / 12.0;
            world.obstacles.push_back({{goal.x + 2.0 * std::cos(a), goal.y + 2.0 * std::sin(a)}, 0.4, 0.1});
        }
        const sim::GridOracle oracle(world);
        CHECK(oracle.isFreePoint(goal));
        CHECK_FALSE(oracle.connected({1.0, 1.0}, goal));
        CHECK(oracle.connected({5.5, 4.5}, goal));  // inside the ring
        CHECK(oracle.connected({1.0, 1.0}, {9.0, 9.0}));
        const sim::GridSolution s = oracle.solve({1.0, 1.0}, {{9.0, 1.0}, goal, {5.5, 5.5}});
        REQUIRE(s.legs.size() == 3);
        CHECK(s.legs[0].solvable);
        CHECK_FALSE(s.legs[1].solvable);
        CHECK(s.legs[2].solvable);
        CHECK_FALSE(s.solvable);
        CHECK(s.totalLengthM == doctest::Approx(s.legs[0].lengthM + s.legs[2].lengthM));
        CHECK(s.legs[0].lengthM == doctest::Approx(8.0).epsilon(0.01));
    }
    SUBCASE("walled box") {
        sim::GridWorld world = room(10.0, 10.0);
        world.walls.push_back({{4.0, 4.0}, {6.0, 4.0}});
        world.walls.push_back({{6.0, 4.0}, {6.0, 6.0}});
        world.walls.push_back({{6.0, 6.0}, {4.0, 6.0}});
        world.walls.push_back({{4.0, 6.0}, {4.0, 4.0}});
        const sim::GridOracle oracle(world);
        CHECK_FALSE(oracle.connected({1.0, 1.0}, {5.0, 5.0}));
        // A doorway wider than twice the wall keep-out (0.4 m) opens it.
        world.walls[4] = {{4.0, 4.0}, {4.7, 4.0}};
        world.walls.push_back({{5.3, 4.0}, {6.0, 4.0}});
        CHECK(sim::GridOracle(world).connected({1.0, 1.0}, {5.0, 5.0}));
        // One narrower than that keeps it closed.
        world.walls[4] = {{4.0, 4.0}, {4.82, 4.0}};
        world.walls.back() = {{5.18, 4.0}, {6.0, 4.0}};
        CHECK_FALSE(sim::GridOracle(world).connected({1.0, 1.0}, {5.0, 5.0}));
    }
}

TEST_CASE("grid oracle: no corner cutting through a wall thinner than a cell") {
    // A wall along the grid's diagonal, kept at 1 cm: only the cells it runs through are
    // blocked, and their diagonal neighbours either side are free. A diagonal or knight move
    // between those would cross the wall; the continuous free set is split in two.
    sim::GridWorld world = room(6.0, 6.0);
    world.wallClearanceM = 0.01;
    world.clearanceM = 0.0;
    world.walls.push_back({{0.0, 0.0}, {6.0, 6.0}});
    const sim::GridOracle oracle(world);
    CHECK(oracle.isFreeCell(41, 40));
    CHECK(oracle.isFreeCell(40, 41));
    CHECK_FALSE(oracle.isFreeCell(40, 40));
    CHECK_FALSE(oracle.connected({4.0, 2.0}, {2.0, 4.0}));
    CHECK(oracle.connected({4.0, 2.0}, {5.0, 1.0}));
}

TEST_CASE("grid oracle: a gap just narrower than the two margins is blocked, just wider is open") {
    // A chain of overlapping discs across the room at y = 3 with one gap: centres D apart.
    const double r = 0.3;
    const double d = 0.1;
    for (const double delta : {-0.06, +0.06, -0.1, +0.1}) {
        sim::GridWorld world = room(6.0, 6.0);
        const double margin = r + d + world.clearanceM;
        const double gapCentres = 2 * margin + delta;
        double x = 0.2;
        for (; x <= 2.0 + 1e-9; x += 0.6) {
            world.obstacles.push_back({{x, 3.0}, r, d});
        }
        const double left = x - 0.6;
        for (x = left + gapCentres; x <= 6.0; x += 0.6) {
            world.obstacles.push_back({{x, 3.0}, r, d});
        }
        world.obstacles.push_back({{6.0, 3.0}, r, d});
        const double mid = left + gapCentres / 2;
        const sim::GridOracle oracle(world);
        double length = 0.0;
        const bool open = oracle.route({mid, 1.0}, {mid, 5.0}, length);
        CAPTURE(delta);
        CHECK(open == (delta > 0));
        if (open) {
            CHECK(length >= 4.0);
            CHECK(length <= kDirectionError * 4.0 + 3 * kH);
        }
    }
}

TEST_CASE("grid oracle: a 12 m room with 16 discs solves a leg in tens of milliseconds") {
    sim::GridWorld world = room(12.0, 12.0);
    sim::Rng rng(11);
    for (int k = 0; k < 16; ++k) {
        world.obstacles.push_back({{rng.uniform(2.0, 10.0), rng.uniform(2.0, 10.0)}, rng.uniform(0.1, 0.8), 0.3});
    }
    using Clock = std::chrono::steady_clock;
    const auto ms = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double, std::milli>(b - a).count();
    };
    const auto t0 = Clock::now();
    const sim::GridOracle oracle(world);
    const auto t1 = Clock::now();
    double length = 0.0;
    const bool ok = oracle.route({0.5, 0.5}, {11.5, 11.5}, length);
    const auto t2 = Clock::now();
    // The worst case: a goal walled in, so the search exhausts the start's whole component.
    world.walls.push_back({{11.0, 11.0}, {11.0, 12.0}});
    world.walls.push_back({{11.0, 11.0}, {12.0, 11.0}});
    const sim::GridOracle walled(world);
    const auto t3 = Clock::now();
    const bool unreachable = walled.connected({0.5, 0.5}, {11.7, 11.7});
    const auto t4 = Clock::now();
    CHECK(ok);
    CHECK_FALSE(unreachable);
    MESSAGE("grid 240 x 240: build " << ms(t0, t1) << " ms, corner-to-corner leg " << ms(t1, t2)
                                     << " ms, exhaustive search " << ms(t3, t4) << " ms");
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
    CHECK(ms(t0, t4) < 400.0);  // generous: the figure is about 20 ms, on a loaded machine too
#endif
}
