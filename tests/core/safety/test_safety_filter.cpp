// SPDX-License-Identifier: MIT
// SafetyFilter: closed-loop forward invariance, bad input, nominal command, inflation geometry.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "earshot/math/scalar.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/timing/control_period.hpp"
#include "filter_calls.hpp"
#include "unicycle_reference.hpp"

using earshot::ControlPeriod;
using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

namespace {

// h1 of the physical obstacle at a double-precision position (circle: the safety that matters;
// for the ellipse mode the ellipse itself, which contains the circle).
double h1Circle(const safety::Obstacle& o, double x, double y, double r) {
    const double dx = x - o.center.x(), dy = y - o.center.y();
    return (dx * dx + dy * dy) / (r * r) - 1.0;
}

double h1Ellipse(const safety::Obstacle& o, double x, double y, double a, double b, double phi) {
    const double dx = x - o.center.x(), dy = y - o.center.y();
    const double u = (std::cos(phi) * dx + std::sin(phi) * dy) / a;
    const double w = (-std::sin(phi) * dx + std::cos(phi) * dy) / b;
    return u * u + w * w - 1.0;
}

struct InvarianceStats {
    double minH1 = 1e9;
    long infeasible = 0;
    long steps = 0;
    int reached = 0;
};

// Closed loop: the filter at the control period, the plant by RK4 at 1 ms under a zero-order
// hold, h1 of every barrier checked at every 1 ms substep.
void runClosedLoop(safety::BarrierMode mode, ControlPeriod period, int trials, InvarianceStats& st) {
    std::mt19937_64 rng(mode == safety::BarrierMode::Circular ? 101 : 202);
    std::uniform_real_distribution<double> u01(0, 1);
    safety::FilterParams params;
    params.mode = mode;
    const float dtS = period.seconds();
    for (int trial = 0; trial < trials; ++trial) {
        safety::SafetyFilter filter(params, period);
        safety::World world;
        safety::FilterInputs in;
        in.goal = Vec2f(8.0f, float(2.0 + 1.5 * u01(rng)));
        world.obstacles.resize(1 + trial % 4);
        for (safety::Obstacle& o : world.obstacles) {
            o.radiusM = float(0.25 + 0.3 * u01(rng));
            o.center = Vec2f(float(2.5 + 4.0 * u01(rng)), float(1.0 + 3.5 * u01(rng)));
        }
        // A safe start at rest (h1 > 0 and h2 = c1 h1 > 0 for every barrier).
        reference::State s{0.5, 1.0 + 3.5 * u01(rng), 0.0, (u01(rng) - 0.5)};
        const int ticks = int(40.0 / dtS);
        const int sub = int(std::lround(dtS / 0.001));
        for (int k = 0; k < ticks; ++k) {
            in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
            const safety::FilterOutputs out = support::step(filter, world, in);
            REQUIRE(out.status != safety::FilterStatus::InvalidInput);
            if (out.status == safety::FilterStatus::Infeasible) ++st.infeasible;
            ++st.steps;
            for (int j = 0; j < sub; ++j) {
                s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                for (int i = 0; i < world.obstacles.size(); ++i) {
                    const auto& o = world.obstacles[i];
                    const auto& rep = out.barriers[i];
                    const double h = mode == safety::BarrierMode::Circular
                                         ? h1Circle(o, s.x, s.y, o.radiusM)
                                         : h1Ellipse(o, s.x, s.y, rep.semiMajorM, rep.semiMinorM, rep.phiRad);
                    st.minH1 = std::min(st.minH1, h);
                }
            }
            if (std::hypot(s.x - in.goal.x(), s.y - in.goal.y()) < 0.25) {
                ++st.reached;
                break;
            }
        }
    }
}

}  // namespace

TEST_CASE("closed loop from safe starts never enters a barrier (RK4 at 1 ms, ZOH at dt)") {
    // Tolerance: h1 >= -1e-3 (about 0.2 mm at r = 0.4 m): the CBF guarantee is for continuous
    // time; the zero-order hold at dt adds an O(dt^2) excursion, measured below.
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        for (const std::uint32_t us : {100000u, 20000u}) {
            const ControlPeriod period(us);
            const float dt = period.seconds();
            InvarianceStats st;
            runClosedLoop(mode, period, 60, st);
            const char* name = mode == safety::BarrierMode::Circular ? "circular" : "elliptical";
            MESSAGE(std::string(name) << " dt=" << dt << ": min h1 = " << st.minH1 << ", reached " << st.reached
                                      << "/60, infeasible steps " << st.infeasible << "/" << st.steps);
            CHECK(st.minH1 >= -1e-3);
            CHECK(st.infeasible == 0);
        }
    }
}

TEST_CASE("the unfiltered nominal command does collide (the test above can fail)") {
    InvarianceStats st;
    runClosedLoop(safety::BarrierMode::Nominal, ControlPeriod(100000), 60, st);
    CHECK(st.minH1 < -0.1);
}

TEST_CASE("bad input: braking command, no steering, counted") {
    safety::SafetyFilter filter;
    safety::World goodWorld;
    REQUIRE(goodWorld.obstacles.push({Vec2f(2, 0), 0.4f, 0.2f}));
    safety::FilterInputs good;
    good.state = UnicycleState{0, 0, 0.4f, 0};
    good.goal = Vec2f(5, 0);
    REQUIRE(support::step(filter, goodWorld, good).status == safety::FilterStatus::Ok);

    auto expectBrakeOf = [&](safety::SafetyFilter& f, const safety::World& world, const safety::FilterInputs& in,
                             float expectedA) {
        const auto before = f.faults().invalidInput;
        const auto out = support::step(f, world, in);
        CHECK(out.status == safety::FilterStatus::InvalidInput);
        CHECK(out.u.x() == doctest::Approx(expectedA));
        CHECK(out.u.y() == 0.0f);
        CHECK(out.vCommandMps == 0.0f);
        CHECK(f.faults().invalidInput == before + 1);
    };
    auto expectBrake = [&](const safety::FilterInputs& in, float expectedA) {
        expectBrakeOf(filter, goodWorld, in, expectedA);
    };
    auto expectBrakeInWorld = [&](const safety::World& world, float expectedA) {
        expectBrakeOf(filter, world, good, expectedA);
    };
    auto in = good;
    in.state.x = NAN;
    expectBrake(in, -2.5f);  // -v/dt = -4, saturated to -a_max
    in = good;
    in.state.v = INFINITY;
    expectBrake(in, 0.0f);  // speed unknown: no acceleration either way
    in = good;
    in.state.v = 0.1f;
    in.goal.y() = NAN;
    expectBrake(in, -1.0f);  // -v/dt
    safety::World world = goodWorld;
    world.obstacles[0].radiusM = 0.0f;
    expectBrakeInWorld(world, -2.5f);
    world = goodWorld;
    world.obstacles[0].dBaseM = -0.1f;
    expectBrakeInWorld(world, -2.5f);
    in = good;
    in.risk = NAN;
    expectBrake(in, -2.5f);
    in = good;
    in.risk = 1.5f;
    expectBrake(in, -2.5f);
    // An unknown barrier mode (a corrupted parameter) is invalid input too.
    safety::FilterParams badMode;
    badMode.mode = static_cast<safety::BarrierMode>(3);
    safety::SafetyFilter badModeFilter(badMode);
    expectBrakeOf(badModeFilter, goodWorld, good, -2.5f);
    // An obstacle count out of range cannot reach the filter: the World's obstacles are a
    // fixed-capacity Vector, which refuses a push when full and clamps resize to [0, capacity].
    world = goodWorld;
    world.obstacles.resize(safety::kMaxObstacles + 1);
    CHECK(world.obstacles.size() == safety::kMaxObstacles);
    CHECK_FALSE(world.obstacles.push({Vec2f(2, 0), 0.4f, 0.2f}));
    CHECK(world.obstacles.size() == safety::kMaxObstacles);
    world.obstacles.resize(-1);
    CHECK(world.obstacles.size() == 0);
    CHECK(support::step(filter, world, good).status == safety::FilterStatus::Ok);
    CHECK(support::step(filter, world, good).barriers.size() == 0);
    world.walls.resize(safety::kMaxWalls + 1);
    CHECK(world.walls.size() == safety::kMaxWalls);
    CHECK_FALSE(world.walls.push({Vec2f(0, 0), Vec2f(1, 0), 0.1f}));
    world.walls.resize(-1);
    CHECK(world.walls.size() == 0);
}

TEST_CASE("nominal command matches the paper's law (double reference)") {
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Nominal;
    safety::SafetyFilter filter(params);
    const safety::World world;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> d(-1, 1);
    for (int k = 0; k < 2000; ++k) {
        safety::FilterInputs in;
        in.state = UnicycleState{float(5 * d(rng)), float(5 * d(rng)), float(2 * d(rng)), float(4 * d(rng))};
        in.goal = Vec2f(float(5 * d(rng)), float(5 * d(rng)));
        const auto out = support::step(filter, world, in);
        const double thDes = std::atan2(double(in.goal.y()) - in.state.y, double(in.goal.x()) - in.state.x);
        const double err = std::remainder(double(in.state.theta) - thDes, 2 * M_PI);
        const double a = std::clamp(-1.0 * (double(in.state.v) - 0.5), -2.5, 2.5);
        const double w = std::clamp(-1.0 * err, -1.0, 1.0);
        CHECK(out.u.x() == doctest::Approx(a).epsilon(1e-5));
        if (std::fabs(std::fabs(err) - M_PI) > 1e-4) {  // at +-pi both signs are right
            CHECK(out.u.y() == doctest::Approx(w).epsilon(1e-4));
        }
        CHECK(out.u == out.uNom);
        CHECK(out.vCommandMps == doctest::Approx(in.state.v + out.u.x() * 0.1f));
    }
}

TEST_CASE("risk inflates both semi-axes, the ellipse points at the goal") {
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Elliptical;
    safety::SafetyFilter elliptical(params);
    params.mode = safety::BarrierMode::Circular;
    safety::SafetyFilter circular(params);
    safety::World world;
    REQUIRE(world.obstacles.push({Vec2f(1, 0), 0.4f, 0.2f}));
    safety::FilterInputs in;
    in.state = UnicycleState{0, 0, 0.3f, 0};
    in.goal = Vec2f(4, 3);
    in.risk = 1.0f;
    auto out = support::step(elliptical, world, in);
    CHECK(out.barriers[0].semiMinorM == doctest::Approx(0.6));
    CHECK(out.barriers[0].semiMajorM == doctest::Approx(1.8 * 0.4 + 0.2));
    CHECK(out.barriers[0].phiRad == doctest::Approx(std::atan2(3.0, 3.0)));
    in.risk = 0.0f;
    out = support::step(circular, world, in);
    CHECK(out.barriers[0].semiMinorM == doctest::Approx(0.4));
    CHECK(out.barriers[0].semiMajorM == doctest::Approx(0.4));
    // h1 of the circle at the robot: |p - c|^2 / r^2 - 1 = 1/0.16 - 1
    CHECK(out.barriers[0].h1 == doctest::Approx(1.0 / 0.16 - 1.0).epsilon(1e-5));
}

TEST_CASE("an optimal filter output satisfies every reported constraint row") {
    std::mt19937 rng(10);
    std::uniform_real_distribution<double> d(0, 1);
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Elliptical;
    safety::SafetyFilter elliptical(params);
    params.mode = safety::BarrierMode::Circular;
    safety::SafetyFilter circular(params);
    long optimal = 0;
    for (int k = 0; k < 20000; ++k) {
        safety::SafetyFilter& filter = (k % 2) ? circular : elliptical;
        safety::World world;
        safety::FilterInputs in;
        in.state =
            UnicycleState{float(10 * d(rng)), float(10 * d(rng)), float(2 * d(rng) - 0.5), float(7 * d(rng) - 3.5)};
        in.goal = Vec2f(float(10 * d(rng)), float(10 * d(rng)));
        world.obstacles.resize(1 + k % safety::kMaxObstacles);
        in.risk = float(d(rng));
        for (safety::Obstacle& o : world.obstacles) {
            o = {Vec2f(float(10 * d(rng)), float(10 * d(rng))), float(0.1 + 0.5 * d(rng)), float(0.3 * d(rng))};
        }
        const auto out = support::step(filter, world, in);
        REQUIRE(out.status != safety::FilterStatus::InvalidInput);
        CHECK(std::fabs(out.u.x()) <= 2.5f);
        CHECK(std::fabs(out.u.y()) <= 1.0f);
        REQUIRE(out.barriers.size() == world.obstacles.size());
        // The paper modes' physical fallback commands no QP point (test_physical_fallback.cpp).
        if (out.relaxation == safety::Relaxation::PhysicalFallback) continue;
        for (const auto& b : out.barriers) {
            if (b.dropped) continue;
            const double lhs = double(b.lgH2.x()) * out.u.x() + double(b.lgH2.y()) * out.u.y();
            const double scale = std::hypot(b.lgH2.x(), b.lgH2.y());
            CHECK(lhs >= b.rhs - 2e-5 * std::max(1.0, scale) - 1e-5 * std::fabs(b.rhs));
        }
        if (out.status == safety::FilterStatus::Ok) ++optimal;
    }
    CHECK(optimal > 1000);
}

TEST_CASE("infeasible geometry: no row is dropped, the physical fallback holds, the fault counted") {
    // The relaxation chain's last level (relax on): the physical circles conflict too, so the
    // physical fallback commands, as in the paper modes, instead of dropping a row.
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Circular;
    params.relax = true;
    safety::SafetyFilter filter(params);
    safety::FilterInputs in;
    // At rest inside two overlapping obstacles: one demands braking, the other speeding up.
    in.state = UnicycleState{0, 0, 0.0f, 0};
    in.goal = Vec2f(5, 0);
    safety::World world;
    REQUIRE(world.obstacles.push({Vec2f(-0.3f, 0.0f), 0.5f, 0.0f}));  // h1 = -0.64: needs a >= 0.8
    REQUIRE(world.obstacles.push({Vec2f(0.25f, 0.0f), 0.5f, 0.0f}));  // h1 = -0.75: needs a <= -1.125
    const auto out = support::step(filter, world, in);
    CHECK(out.status == safety::FilterStatus::Infeasible);
    CHECK(out.relaxation == safety::Relaxation::PhysicalFallback);
    CHECK(filter.faults().infeasible == 1);
    CHECK(filter.faults().droppedRows == 0);
    CHECK_FALSE(out.barriers[0].dropped);
    CHECK_FALSE(out.barriers[1].dropped);
    // Opposite outward normals leave no straight way out: the robot is held where it is.
    CHECK(out.u.x() == 0.0f);
    CHECK(out.u.y() == 0.0f);

    // The paper's filter (relax off) drops no row: its physical fallback holds the robot, since
    // the two outward normals are opposite and no straight line leads away from both.
    params.relax = false;
    safety::SafetyFilter paper(params);
    const auto held = support::step(paper, world, in);
    CHECK(held.status == safety::FilterStatus::Infeasible);
    CHECK(held.relaxation == safety::Relaxation::PhysicalFallback);
    CHECK(paper.faults().infeasible == 1);
    CHECK(paper.faults().physicalFallback == 1);
    CHECK(paper.faults().droppedRows == 0);
    CHECK_FALSE(held.barriers[0].dropped);
    CHECK_FALSE(held.barriers[1].dropped);
    CHECK(held.u.x() == 0.0f);
    CHECK(held.u.y() == 0.0f);
    CHECK(paper.fallbackEngaged());
}
