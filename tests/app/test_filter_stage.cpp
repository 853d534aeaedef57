// SPDX-License-Identifier: MIT
// FilterStage: with the governor and the resolver off it is exactly SafetyFilter::step on the
// configured world; with more obstacles than the filter holds it filters the selection that
// safety::selectMostCritical makes, and counts the ticks that left obstacles out.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "earshot/app/filter_stage.hpp"
#include "earshot/safety/obstacle_selection.hpp"

namespace app = earshot::app;
namespace safety = earshot::safety;
using earshot::UnicycleState;
using earshot::Vec2f;

namespace {

void checkSameReport(const safety::BarrierReport& a, const safety::BarrierReport& b) {
    CHECK(a.h1 == b.h1);
    CHECK(a.h2 == b.h2);
    CHECK(a.lgH2 == b.lgH2);
    CHECK(a.rhs == b.rhs);
    CHECK(a.semiMajorM == b.semiMajorM);
    CHECK(a.semiMinorM == b.semiMinorM);
    CHECK(a.phiRad == b.phiRad);
    CHECK(a.dropped == b.dropped);
    CHECK(a.gradH1 == b.gradH1);
}

/// Bit-for-bit the same outputs (NaN never occurs in outputs: they are always finite).
void checkSameOutputs(const safety::FilterOutputs& a, const safety::FilterOutputs& b) {
    CHECK(a.u == b.u);
    CHECK(a.uNom == b.uNom);
    CHECK(a.status == b.status);
    CHECK(a.qpStatus == b.qpStatus);
    CHECK(a.relaxation == b.relaxation);
    CHECK(a.inflationScale == b.inflationScale);
    CHECK(a.recovering == b.recovering);
    CHECK(a.vCommandMps == b.vCommandMps);
    CHECK(a.dtS == b.dtS);
    REQUIRE(a.barriers.size() == b.barriers.size());
    REQUIRE(a.walls.size() == b.walls.size());
    for (int i = 0; i < a.barriers.size(); ++i) {
        checkSameReport(a.barriers[i], b.barriers[i]);
    }
    for (int i = 0; i < a.walls.size(); ++i) {
        checkSameReport(a.walls[i], b.walls[i]);
    }
}

safety::Obstacle randomObstacle(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float x = 10.0f * u(rng);
    const float y = 10.0f * u(rng);
    const float r = 0.1f + 0.5f * u(rng);
    const float d = 0.3f * u(rng);
    return safety::Obstacle{Vec2f(x, y), r, d};
}

UnicycleState randomState(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float x = 10.0f * u(rng);
    const float y = 10.0f * u(rng);
    const float v = 2.0f * u(rng) - 0.5f;
    const float th = 7.0f * u(rng) - 3.5f;
    return UnicycleState{x, y, v, th};
}

}  // namespace

TEST_CASE("filter stage without governor and resolver equals SafetyFilter::step on the same world and inputs") {
    std::mt19937 rng(71);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const earshot::ControlPeriod periods[] = {earshot::ControlPeriod(100000), earshot::ControlPeriod(20000)};
    for (int trial = 0; trial < 300; ++trial) {
        app::LoopConfig cfg;
        cfg.period = periods[trial % 2];
        cfg.filter.mode = static_cast<safety::BarrierMode>(trial % 3);
        cfg.filter.relax = (trial / 3) % 2 == 1;
        const int obstacles = trial % (safety::kMaxObstacles + 1);
        for (int i = 0; i < obstacles; ++i) {
            REQUIRE(cfg.obstacles.push(randomObstacle(rng)));
        }
        for (int i = 0; i < trial % 3; ++i) {
            const float ax = 10.0f * u(rng);
            const float ay = 10.0f * u(rng);
            REQUIRE(cfg.walls.push(safety::Wall{Vec2f(ax, ay), Vec2f(ax + 2.0f, ay + 1.0f), 0.15f}));
        }
        app::FilterStage stage(cfg);
        CHECK(stage.world().obstacles.size() == obstacles);
        CHECK(stage.world().walls.size() == cfg.walls.size());

        safety::SafetyFilter filter(cfg.filter, cfg.period);
        safety::World world;
        for (const safety::Obstacle& o : cfg.obstacles) {
            REQUIRE(world.obstacles.push(o));
        }
        world.walls = cfg.walls;
        safety::FilterOutputs staged;
        safety::FilterOutputs direct;
        for (int tick = 0; tick < 8; ++tick) {
            UnicycleState state = randomState(rng);
            if (tick == 5) {
                state.v = NAN;  // invalid input: both brake and count it
            }
            const Vec2f waypoint(10.0f * u(rng), 10.0f * u(rng));
            const float risk = tick % 2 == 0 ? u(rng) : float(tick % 4 == 1);
            stage.run(state, waypoint, waypoint, false, false, risk, staged);
            safety::FilterInputs in;
            in.state = state;
            in.goal = waypoint;
            in.risk = risk;
            filter.step(world, in, direct);
            CAPTURE(trial);
            CAPTURE(tick);
            checkSameOutputs(staged, direct);
            CHECK(stage.enforcedRisk() == risk);
            CHECK(stage.enforcedRiskRate() == 0.0f);
        }
        CHECK(stage.filter().faults().invalidInput == filter.faults().invalidInput);
        CHECK(stage.filter().faults().infeasible == filter.faults().infeasible);
        CHECK(stage.filter().faults().droppedRows == filter.faults().droppedRows);
        CHECK(stage.filter().faults().inflationScaled == filter.faults().inflationScaled);
        CHECK(stage.filter().faults().recovering == filter.faults().recovering);
        CHECK(stage.faults().invalid == filter.faults().invalidInput);
        CHECK(stage.faults().invalid == 1u);
        CHECK(stage.faults().infeasible == filter.faults().infeasible);
        CHECK(stage.faults().obstaclesDropped == 0u);
        CHECK(stage.droppedObstacles() == 0);
        CHECK_FALSE(stage.resolver().escaping());
    }
}

TEST_CASE("filter stage with more obstacles than the filter holds: the selection of selectMostCritical, counted") {
    std::mt19937 rng(73);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (const int n : {safety::kMaxObstacles + 1, 40, app::kMaxWorldObstacles}) {
        CAPTURE(n);
        app::LoopConfig cfg;
        cfg.filter.mode = safety::BarrierMode::Circular;
        for (int i = 0; i < n; ++i) {
            REQUIRE(cfg.obstacles.push(randomObstacle(rng)));
        }
        app::FilterStage stage(cfg);
        safety::SafetyFilter filter(cfg.filter, cfg.period);
        safety::FilterOutputs staged;
        safety::FilterOutputs direct;
        const int ticks = 50;
        for (int tick = 0; tick < ticks; ++tick) {
            const UnicycleState state = randomState(rng);
            const Vec2f waypoint(10.0f * u(rng), 10.0f * u(rng));
            const float risk = float(tick % 2);
            stage.run(state, waypoint, waypoint, false, false, risk, staged);
            safety::World world;
            const int left =
                safety::selectMostCritical(cfg.obstacles.data(), n, state.position(), risk, world.obstacles);
            CHECK(left == n - safety::kMaxObstacles);
            CHECK(stage.droppedObstacles() == left);
            REQUIRE(stage.world().obstacles.size() == world.obstacles.size());
            for (int i = 0; i < world.obstacles.size(); ++i) {
                CHECK(stage.world().obstacles[i].center == world.obstacles[i].center);
                CHECK(stage.world().obstacles[i].radiusM == world.obstacles[i].radiusM);
                CHECK(stage.world().obstacles[i].dBaseM == world.obstacles[i].dBaseM);
            }
            safety::FilterInputs in;
            in.state = state;
            in.goal = waypoint;
            in.risk = risk;
            filter.step(world, in, direct);
            CAPTURE(tick);
            checkSameOutputs(staged, direct);
        }
        CHECK(stage.faults().obstaclesDropped == static_cast<std::uint32_t>(ticks));
    }
    // Exactly the filter's capacity: no selection, the configured order, nothing counted.
    app::LoopConfig cfg;
    for (int i = 0; i < safety::kMaxObstacles; ++i) {
        REQUIRE(cfg.obstacles.push(randomObstacle(rng)));
    }
    app::FilterStage stage(cfg);
    safety::FilterOutputs out;
    stage.run(randomState(rng), Vec2f(5, 5), Vec2f(5, 5), false, false, 1.0f, out);
    REQUIRE(stage.world().obstacles.size() == safety::kMaxObstacles);
    for (int i = 0; i < safety::kMaxObstacles; ++i) {
        CHECK(stage.world().obstacles[i].center == cfg.obstacles[i].center);
    }
    CHECK(stage.droppedObstacles() == 0);
    CHECK(stage.faults().obstaclesDropped == 0u);
}

TEST_CASE("filter stage with the governor: the enforced risk ramps at the bounded rate, never a negative rate") {
    app::LoopConfig cfg;
    cfg.governInflation = true;
    cfg.governor.maxRiskRatePerS = 2.0f;
    app::FilterStage stage(cfg);  // no obstacles: growth is always safe
    safety::FilterOutputs out;
    const UnicycleState state{0, 0, 0.3f, 0};
    stage.run(state, Vec2f(5, 0), Vec2f(5, 0), false, false, 1.0f, out);
    CHECK(stage.enforcedRisk() == 0.0f);
    CHECK(static_cast<double>(stage.enforcedRiskRate()) == doctest::Approx(2.0));
    for (int k = 0; k < 10; ++k) {
        stage.run(state, Vec2f(5, 0), Vec2f(5, 0), false, false, 1.0f, out);
    }
    CHECK(static_cast<double>(stage.enforcedRisk()) == doctest::Approx(1.0));
    stage.run(state, Vec2f(5, 0), Vec2f(5, 0), false, false, 0.0f, out);
    CHECK(static_cast<double>(stage.enforcedRisk()) == doctest::Approx(1.0));
    CHECK(stage.enforcedRiskRate() == 0.0f);  // shrinking is held static for the tick
    stage.run(state, Vec2f(5, 0), Vec2f(5, 0), false, false, 0.0f, out);
    CHECK(static_cast<double>(stage.enforcedRisk()) == doctest::Approx(0.8));
    CHECK(stage.enforcedRiskRate() == 0.0f);
}
