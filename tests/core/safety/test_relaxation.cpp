// SPDX-License-Identifier: MIT
// The relaxation chain: an abrupt inflation is scaled back, and at the last level physically
// infeasible rows are dropped, least critical first.
#include <doctest/doctest.h>

#include "earshot/safety/safety_filter.hpp"
#include "filter_calls.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

TEST_CASE("relaxation chain: an abrupt inflation is scaled back instead of failing") {
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Circular;
    safety::World world;
    REQUIRE(world.obstacles.push({Vec2f(1.0f, 0.0f), 0.4f, 0.5f}));
    safety::FilterInputs in;
    in.goal = Vec2f(5, 0);
    in.state = UnicycleState{0.35f, 0.0f, 0.5f, 0.0f};  // 0.25 m outside the physical radius, closing
    in.risk = 1.0f;                                     // margin suddenly 0.5 m: robot inside it

    safety::SafetyFilter paperFilter(params);
    const auto paper = support::step(paperFilter, world, in);
    CHECK(paper.status == safety::FilterStatus::Infeasible);

    params.relax = true;
    safety::SafetyFilter relaxed(params);
    const auto out = support::step(relaxed, world, in);
    CHECK(out.status == safety::FilterStatus::Ok);
    CHECK(out.relaxation == safety::Relaxation::InflationScaled);
    CHECK(out.inflationScale >= 0.0f);
    CHECK(out.inflationScale < 1.0f);
    CHECK(relaxed.faults().inflationScaled == 1);
    // The command satisfies the physical-radius barrier (recomputed without inflation).
    auto physicalIn = in;
    physicalIn.risk = 0.0f;
    const auto phys = support::evaluate(relaxed, world, physicalIn);
    const auto& row = phys.barriers[0];
    CHECK(row.lgH2.dot(out.u) >= row.rhs - 1e-4f);
    // ... and the scaled margin reported is the one enforced.
    CHECK(out.barriers[0].semiMinorM == doctest::Approx(0.4 + 0.5 * out.inflationScale).epsilon(1e-5));
}

TEST_CASE("relaxation chain, last levels: physical circles, then the physical fallback, never a dropped row") {
    safety::FilterParams params;
    params.relax = true;
    params.mode = safety::BarrierMode::Circular;
    safety::SafetyFilter filter(params);
    safety::World world;
    REQUIRE(world.obstacles.push({Vec2f(-0.3f, 0.0f), 0.5f, 0.1f}));
    REQUIRE(world.obstacles.push({Vec2f(0.25f, 0.0f), 0.5f, 0.1f}));
    safety::FilterInputs in;
    in.state = UnicycleState{0, 0, 0.0f, 0};
    in.goal = Vec2f(5, 0);
    in.risk = 1.0f;
    const auto out = support::step(filter, world, in);
    CHECK(out.status == safety::FilterStatus::Infeasible);
    CHECK(out.relaxation == safety::Relaxation::PhysicalFallback);
    CHECK(out.inflationScale == 0.0f);
    CHECK_FALSE(out.barriers[0].dropped);
    CHECK_FALSE(out.barriers[1].dropped);

    // Elliptical: an obstacle's ellipse is larger than its circle. A robot clear of the circles
    // but inside ellipses that conflict gets the physical circles enforced, not a dropped row.
    safety::FilterParams ellipse = params;
    ellipse.mode = safety::BarrierMode::Elliptical;
    ellipse.aspect = 2.5f;
    safety::SafetyFilter elliptical(ellipse);
    safety::World pair;
    // Ahead and behind on the x axis, each 0.7 m away, radius 0.5: inside both goal-aligned
    // ellipses (semi-major 1.25 along x), outside both circles.
    REQUIRE(pair.obstacles.push({Vec2f(0.7f, 0.0f), 0.5f, 0.0f}));
    REQUIRE(pair.obstacles.push({Vec2f(-0.7f, 0.0f), 0.5f, 0.0f}));
    safety::FilterInputs at;
    at.state = UnicycleState{0, 0, 0.0f, 0};
    at.goal = Vec2f(5, 0);
    // The ellipses themselves: inside both (the oracle: the quadratic form at the robot).
    for (const auto& o : pair.obstacles) {
        const double dx = -double(o.center.x()) / (2.5 * 0.5);
        const double dy = -double(o.center.y()) / 0.5;
        CHECK(dx * dx + dy * dy - 1.0 < 0.0);
    }
    const auto e = support::step(elliptical, pair, at);
    CHECK(e.status == safety::FilterStatus::Infeasible);
    CHECK(e.relaxation == safety::Relaxation::PhysicalCircles);
    // The reports describe what was enforced: the circles, which the robot is outside of.
    for (const auto& b : e.barriers) {
        CHECK(b.semiMajorM == b.semiMinorM);
        CHECK(b.h1 > 0.0f);
        CHECK_FALSE(b.dropped);
        CHECK(double(b.lgH2.x()) * e.u.x() + double(b.lgH2.y()) * e.u.y() >= b.rhs - 1e-5);
    }
}
