// SPDX-License-Identifier: MIT
// PlanningMap: separated() against a brute-force flood fill of the free space in double
// precision on random sites (loose discs, clusters, rings, walled boxes with and without doors,
// walls with doorways); the goal inside a physical radius is GoalBlocked; shapes shrink around a
// start (or a goal) inside a margin.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "earshot/nav/planning_map.hpp"
#include "lcg.hpp"
#include "nav_sites.hpp"

using earshot::Vec2f;
namespace nav = earshot::nav;
namespace safety = earshot::safety;

namespace {

constexpr double kClearance = 0.05;

/// 4-connected flood fill over cell centres of [0, 12]^2 at cell size h: a centre is free when
/// it lies `grow` or more outside every shape (shapes at their margin plus kClearance; grow < 0
/// shrinks them). With |grow| >= h the answer is exact in one direction: connected with
/// grow = +h means a free path exists (every point of a move is within h/2 of a free centre);
/// not connected with grow = -h means none exists (a free path keeps its cells' centres within
/// h/sqrt(2) of it).
bool floodConnected(const support::NavSite& s, double h, double grow) {
    const int n = static_cast<int>(12.0 / h);
    std::vector<unsigned char> free(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 1);
    auto at = [&](int i, int j) {
        return static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
    };
    auto rasterise = [&](double x0, double y0, double x1, double y1, auto&& inside) {
        const int i0 = std::max(0, static_cast<int>(x0 / h) - 1), i1 = std::min(n - 1, static_cast<int>(x1 / h) + 1);
        const int j0 = std::max(0, static_cast<int>(y0 / h) - 1), j1 = std::min(n - 1, static_cast<int>(y1 / h) + 1);
        for (int j = j0; j <= j1; ++j) {
            for (int i = i0; i <= i1; ++i) {
                if (inside((i + 0.5) * h, (j + 0.5) * h)) free[at(i, j)] = 0;
            }
        }
    };
    for (const support::SiteDisc& d : s.discs) {
        const double keep = d.r + d.d + kClearance + grow;
        rasterise(d.x - keep, d.y - keep, d.x + keep, d.y + keep,
                  [&](double x, double y) { return std::hypot(x - d.x, y - d.y) < keep; });
    }
    for (const support::SiteWall& w : s.walls) {
        const double keep = s.wallClearance + kClearance + grow;
        rasterise(std::min(w.ax, w.bx) - keep, std::min(w.ay, w.by) - keep, std::max(w.ax, w.bx) + keep,
                  std::max(w.ay, w.by) + keep, [&](double x, double y) {
                      return support::segmentPointDistance(w.ax, w.ay, w.bx, w.by, x, y) < keep;
                  });
    }
    const int si = static_cast<int>(s.sx / h), sj = static_cast<int>(s.sy / h);
    const int gi = static_cast<int>(s.gx / h), gj = static_cast<int>(s.gy / h);
    REQUIRE(free[at(si, sj)] != 0);
    REQUIRE(free[at(gi, gj)] != 0);
    std::vector<int> stack{si + n * sj};
    free[at(si, sj)] = 2;
    while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        const int i = c % n, j = c / n;
        if (i == gi && j == gj) return true;
        const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
        for (const auto& q : next) {
            if (q[0] < 0 || q[1] < 0 || q[0] >= n || q[1] >= n || free[at(q[0], q[1])] != 1) continue;
            free[at(q[0], q[1])] = 2;
            stack.push_back(q[0] + n * q[1]);
        }
    }
    return false;
}

}  // namespace

TEST_CASE("planning map: separated() agrees with a flood fill of the free space on random sites") {
    support::Lcg rng{2024};
    constexpr double kH = 0.02;
    int decided = 0;
    int separatedCount = 0;
    int ambiguous = 0;
    for (int k = 0; k < 400; ++k) {
        const support::NavSite site = support::randomNavSite(rng, kClearance, 0.12);
        nav::PlanningMap map;
        REQUIRE(map.build(site.world(), site.start(), site.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        const bool separated = map.separated();
        const bool surelyConnected = floodConnected(site, kH, kH);
        const bool surelyBlocked = !floodConnected(site, kH, -kH);
        CAPTURE(k);
        CAPTURE(site.sx);
        CAPTURE(site.sy);
        CAPTURE(site.gx);
        CAPTURE(site.gy);
        if (surelyConnected) {
            CHECK_FALSE(separated);
        } else if (surelyBlocked) {
            CHECK(separated);
        } else {
            ++ambiguous;
            continue;
        }
        ++decided;
        separatedCount += separated ? 1 : 0;
    }
    MESSAGE("separated(): " << decided << " sites decided (" << separatedCount << " separated), " << ambiguous
                            << " within a cell of the boundary");
    CHECK(decided >= 360);
    CHECK(separatedCount >= 60);
    CHECK(decided - separatedCount >= 150);
}

TEST_CASE("planning map: enclosures by hand (a ring, a box, a box with a door, a chain across a room)") {
    const nav::MapParams params{kClearance};
    SUBCASE("ring of overlapping discs around the goal, and around the start") {
        safety::World w;
        for (int k = 0; k < 10; ++k) {
            const float a = 0.6283185f * static_cast<float>(k);
            (void)w.obstacles.push(
                safety::Obstacle{Vec2f(5.0f + 1.5f * std::cos(a), 5.0f + 1.5f * std::sin(a)), 0.4f, 0.1f});
        }
        nav::PlanningMap map;
        REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.2f, 4.9f), params) == nav::MapStatus::Ok);
        CHECK(map.separated());
        REQUIRE(map.build(w, Vec2f(5.2f, 4.9f), Vec2f(9.0f, 9.0f), params) == nav::MapStatus::Ok);
        CHECK(map.separated());
        REQUIRE(map.build(w, Vec2f(5.2f, 4.9f), Vec2f(4.6f, 5.3f), params) == nav::MapStatus::Ok);
        CHECK_FALSE(map.separated());  // both inside
        REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(9.0f, 9.5f), params) == nav::MapStatus::Ok);
        CHECK_FALSE(map.separated());  // both outside, the straight line crosses the ring twice
    }
    SUBCASE("walled box: closed, a door wider than the two keep-outs, a narrower one") {
        safety::World w;
        const float c = 0.15f;
        (void)w.walls.push(safety::Wall{Vec2f(4.0f, 4.0f), Vec2f(6.0f, 4.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(6.0f, 4.0f), Vec2f(6.0f, 6.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(6.0f, 6.0f), Vec2f(4.0f, 6.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(4.0f, 6.0f), Vec2f(4.0f, 4.0f), c});
        nav::PlanningMap map;
        REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.0f, 5.0f), params) == nav::MapStatus::Ok);
        CHECK(map.separated());
        // Door 0.5 m > 2 (0.15 + 0.05): open.
        w.walls[0] = safety::Wall{Vec2f(4.0f, 4.0f), Vec2f(4.75f, 4.0f), c};
        (void)w.walls.push(safety::Wall{Vec2f(5.25f, 4.0f), Vec2f(6.0f, 4.0f), c});
        REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.0f, 5.0f), params) == nav::MapStatus::Ok);
        CHECK_FALSE(map.separated());
        // Door 0.3 m < 0.4 m: closed.
        w.walls[0] = safety::Wall{Vec2f(4.0f, 4.0f), Vec2f(4.85f, 4.0f), c};
        w.walls[4] = safety::Wall{Vec2f(5.15f, 4.0f), Vec2f(6.0f, 4.0f), c};
        REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.0f, 5.0f), params) == nav::MapStatus::Ok);
        CHECK(map.separated());
    }
    SUBCASE("a chain of touching discs across a walled room") {
        safety::World w;
        const float c = 0.15f;
        (void)w.walls.push(safety::Wall{Vec2f(0.0f, 0.0f), Vec2f(8.0f, 0.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(8.0f, 0.0f), Vec2f(8.0f, 6.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(8.0f, 6.0f), Vec2f(0.0f, 6.0f), c});
        (void)w.walls.push(safety::Wall{Vec2f(0.0f, 6.0f), Vec2f(0.0f, 0.0f), c});
        for (int k = 0; k <= 10; ++k) {  // margins 0.35 m, centres 0.6 m apart
            (void)w.obstacles.push(safety::Obstacle{Vec2f(4.0f, 0.6f * static_cast<float>(k)), 0.2f, 0.1f});
        }
        nav::PlanningMap map;
        REQUIRE(map.build(w, Vec2f(1.0f, 3.1f), Vec2f(7.0f, 2.9f), params) == nav::MapStatus::Ok);
        CHECK(map.separated());
        w.obstacles[5] = w.obstacles[10];  // one out: a gap of 1.2 m - 0.7 m = 0.5 m
        w.obstacles.resize(10);
        REQUIRE(map.build(w, Vec2f(1.0f, 3.1f), Vec2f(7.0f, 2.9f), params) == nav::MapStatus::Ok);
        CHECK_FALSE(map.separated());
    }
}

TEST_CASE("planning map: a goal inside a physical radius or a wall clearance is GoalBlocked") {
    safety::World w;
    (void)w.obstacles.push(safety::Obstacle{Vec2f(5.0f, 5.0f), 0.5f, 0.3f});
    (void)w.walls.push(safety::Wall{Vec2f(1.0f, 8.0f), Vec2f(9.0f, 8.0f), 0.15f});
    nav::PlanningMap map;
    const nav::MapParams params{0.1f};
    CHECK(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.3f, 5.2f), params) == nav::MapStatus::GoalBlocked);  // 0.36 < 0.5
    CHECK(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.0f, 7.9f), params) == nav::MapStatus::GoalBlocked);  // 0.1 < 0.15
    // Inside the margin and the clearance band but outside the physical radius: reachable, and
    // the shape shrinks to leave the goal just outside.
    REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.6f, 5.0f), params) == nav::MapStatus::Ok);
    REQUIRE(map.discCount() >= 1);
    CHECK(map.disc(0).radiusM < 0.6f);
    CHECK(map.disc(0).radiusM > 0.59f);
    REQUIRE(map.build(w, Vec2f(1.0f, 1.0f), Vec2f(5.0f, 7.8f), params) == nav::MapStatus::Ok);
    REQUIRE(map.capsuleCount() == 1);
    CHECK(map.capsule(0).radiusM < 0.2f);
    CHECK(map.capsule(0).radiusM > 0.19f);
    // Non-finite input.
    CHECK(map.build(w, Vec2f(NAN, 1.0f), Vec2f(5.0f, 7.8f), params) == nav::MapStatus::Invalid);
}

TEST_CASE("planning map: shapes shrink around a start inside a margin, and the start plans its way out") {
    safety::World w;
    (void)w.obstacles.push(safety::Obstacle{Vec2f(5.0f, 5.0f), 0.5f, 0.4f});
    (void)w.obstacles.push(safety::Obstacle{Vec2f(5.0f, 6.1f), 0.3f, 0.1f});
    (void)w.walls.push(safety::Wall{Vec2f(3.0f, 3.6f), Vec2f(7.0f, 3.6f), 0.15f});
    nav::PlanningMap map;
    const nav::MapParams params{0.1f};
    // 0.7 m from the first centre: inside its 1.0 m keep-out (and physically clear).
    const Vec2f start(5.7f, 5.0f);
    REQUIRE(map.build(w, start, Vec2f(9.0f, 9.0f), params) == nav::MapStatus::Ok);
    REQUIRE(map.discCount() >= 2);
    CHECK(map.disc(0).radiusM == doctest::Approx(0.7f - 1e-3f).epsilon(1e-4));
    CHECK(map.disc(1).radiusM == doctest::Approx(0.5f).epsilon(1e-6));  // untouched
    CHECK((start - map.disc(0).center).norm() > map.disc(0).radiusM);
    CHECK(map.segmentFree(start, start + Vec2f(0.5f, 0.0f), -1, -1));  // straight out is free
    CHECK_FALSE(map.segmentFree(start, Vec2f(4.3f, 5.0f), -1, -1));    // straight through is not
    // Inside the physical radius too: still shrinks, and never below zero.
    REQUIRE(map.build(w, Vec2f(5.1f, 5.0f), Vec2f(9.0f, 9.0f), params) == nav::MapStatus::Ok);
    CHECK(map.disc(0).radiusM == doctest::Approx(0.1f - 1e-3f).epsilon(1e-3));
    // Within a wall's band: its capsule shrinks.
    REQUIRE(map.build(w, Vec2f(3.5f, 3.75f), Vec2f(9.0f, 9.0f), params) == nav::MapStatus::Ok);
    REQUIRE(map.capsuleCount() == 1);
    CHECK(map.capsule(0).radiusM == doctest::Approx(0.15f - 1e-3f).epsilon(1e-3));
    CHECK_FALSE(map.separated());
}
