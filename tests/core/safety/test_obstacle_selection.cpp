// SPDX-License-Identifier: MIT
// Obstacle selection: with more obstacles than capacity the most critical are kept, the rest
// counted, and a bad obstacle is never the one left out.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "earshot/safety/obstacle_selection.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "filter_calls.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

TEST_CASE("more obstacles than capacity: the most critical are kept, the rest counted") {
    std::mt19937_64 rng(51);
    std::uniform_real_distribution<double> u01(0, 1);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 1 + trial % 48;
        std::vector<safety::Obstacle> all(static_cast<std::size_t>(n));
        for (auto& o : all) {
            o = {Vec2f(float(10 * u01(rng)), float(10 * u01(rng))), float(0.1 + 0.5 * u01(rng)), float(0.3 * u01(rng))};
        }
        const UnicycleState s{float(10 * u01(rng)), float(10 * u01(rng)), 0.3f, 0.0f};
        const float risk = trial % 2 ? 1.0f : 0.0f;
        safety::World world;
        const int left = safety::selectMostCritical(all.data(), n, s.position(), risk, world.obstacles);
        CHECK(left == std::max(0, n - safety::kMaxObstacles));
        CHECK(world.obstacles.size() == std::min(n, safety::kMaxObstacles));
        // Oracle: sort all by h1 in double and compare the kept set's worst with the dropped best.
        std::vector<double> h;
        for (const auto& o : all) {
            const double r = o.radiusM + o.dBaseM * risk;
            h.push_back((std::pow(s.x - o.center.x(), 2) + std::pow(s.y - o.center.y(), 2)) / (r * r) - 1);
        }
        std::sort(h.begin(), h.end());
        double keptWorst = -1e9;
        for (const safety::Obstacle& o : world.obstacles) {
            const double r = o.radiusM + o.dBaseM * risk;
            keptWorst =
                std::max(keptWorst, (std::pow(s.x - o.center.x(), 2) + std::pow(s.y - o.center.y(), 2)) / (r * r) - 1);
        }
        CHECK(keptWorst == doctest::Approx(h[static_cast<std::size_t>(world.obstacles.size() - 1)]).epsilon(1e-4));
    }
    // A bad obstacle is never the one left out (the filter must see it and brake).
    std::vector<safety::Obstacle> all(20, safety::Obstacle{Vec2f(5, 5), 0.3f, 0.0f});
    all[19].radiusM = NAN;
    safety::World world;
    (void)safety::selectMostCritical(all.data(), 20, UnicycleState{0, 0, 0, 0}.position(), 0.0f, world.obstacles);
    CHECK(std::isnan(world.obstacles[0].radiusM));
    safety::SafetyFilter filter;
    CHECK(support::step(filter, world, safety::FilterInputs{}).status == safety::FilterStatus::InvalidInput);
}
