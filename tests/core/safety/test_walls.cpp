// SPDX-License-Identifier: MIT
// Walls as barriers (capsules around segments): a robot aimed through a wall never crosses it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earshot/safety/safety_filter.hpp"
#include "filter_calls.hpp"
#include "unicycle_reference.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

namespace {

double segmentDistance(const safety::Wall& w, double x, double y) {
    const double ex = w.b.x() - w.a.x(), ey = w.b.y() - w.a.y();
    double t = ((x - w.a.x()) * ex + (y - w.a.y()) * ey) / (ex * ex + ey * ey);
    t = std::min(1.0, std::max(0.0, t));
    return std::hypot(x - (w.a.x() + t * ex), y - (w.a.y() + t * ey));
}

}  // namespace

TEST_CASE("walls are barriers: a robot aimed through a wall never crosses it") {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> u01(0, 1);
    double minClearance = 1e9;
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        for (int trial = 0; trial < 40; ++trial) {
            safety::FilterParams params;
            params.mode = mode;
            safety::SafetyFilter filter(params);
            safety::World world;
            safety::FilterInputs in;
            // A 4 m x 3 m room; the goal lies outside it, beyond a wall.
            const float c = 0.15f;
            REQUIRE(world.walls.push({Vec2f(0, 0), Vec2f(4, 0), c}));
            REQUIRE(world.walls.push({Vec2f(4, 0), Vec2f(4, 3), c}));
            REQUIRE(world.walls.push({Vec2f(4, 3), Vec2f(0, 3), c}));
            REQUIRE(world.walls.push({Vec2f(0, 3), Vec2f(0, 0), c}));
            in.goal = Vec2f(float(-2 + 8 * u01(rng)), trial % 2 ? -2.0f : 5.0f);
            reference::State s{0.5 + 3 * u01(rng), 0.5 + 2 * u01(rng), 0.0, 2 * M_PI * u01(rng)};
            for (int k = 0; k < 300; ++k) {
                in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
                const auto out = support::step(filter, world, in);
                REQUIRE(out.status == safety::FilterStatus::Ok);
                for (int j = 0; j < 100; ++j) {
                    s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                    for (const safety::Wall& w : world.walls) {
                        minClearance = std::min(minClearance, segmentDistance(w, s.x, s.y));
                    }
                }
            }
        }
    }
    MESSAGE("minimum distance to a wall: " << minClearance << " m (clearance 0.15 m)");
    CHECK(minClearance >= 0.15 - 1e-4);
}
