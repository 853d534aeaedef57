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

TEST_CASE("relaxation chain, last level: physically infeasible rows are dropped, least critical first") {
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
    CHECK(out.relaxation == safety::Relaxation::RowsDropped);
    CHECK(out.inflationScale == 0.0f);
    CHECK(out.barriers[0].dropped);
    CHECK_FALSE(out.barriers[1].dropped);
}
