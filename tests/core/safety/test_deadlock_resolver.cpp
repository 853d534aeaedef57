// SPDX-License-Identifier: MIT
// Deadlock resolution: head-on obstacles (the classic CBF-QP equilibrium) are passed, the barrier
// is never entered.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "earshot/safety/deadlock_resolver.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "filter_calls.hpp"
#include "unicycle_reference.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

namespace {

struct DeadlockRun {
    bool reached = false;
    double minH1 = 1e9;
    double pathM = 0;
    double timeS = 0;
    unsigned escapes = 0;
};

// Obstacle dead on the line start -> goal: the classic CBF-QP equilibrium.
DeadlockRun runHeadOn(safety::BarrierMode mode, bool resolve, double lateral) {
    safety::FilterParams params;
    params.mode = mode;
    safety::SafetyFilter filter(params);
    safety::DeadlockResolver resolver;
    safety::World world;
    REQUIRE(world.obstacles.push({Vec2f(3.0f, float(lateral)), 0.5f, 0.0f}));
    safety::FilterInputs in;
    const Vec2f waypoint(6.0f, 0.0f);
    reference::State s{0.0, 0.0, 0.0, 0.0};
    safety::FilterOutputs previous;
    DeadlockRun run;
    for (int k = 0; k < 600; ++k) {
        in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
        in.goal = waypoint;
        if (resolve) {
            in.steerTarget = resolver.update(world, in, previous, 0.25f);
            in.steerOverride = resolver.escaping();
        }
        const auto out = support::step(filter, world, in);
        // Telemetry for the resolver refers to the real waypoint's barrier geometry.
        previous = out;
        for (int j = 0; j < 100; ++j) {
            const double x0 = s.x, y0 = s.y;
            s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
            run.pathM += std::hypot(s.x - x0, s.y - y0);
            run.minH1 = std::min(run.minH1, std::hypot(s.x - 3.0, s.y - lateral) / 0.5 - 1.0);
        }
        if (std::hypot(s.x - waypoint.x(), s.y - waypoint.y()) < 0.25) {
            run.reached = true;
            run.timeS = 0.1 * (k + 1);
            break;
        }
    }
    run.escapes = resolver.escapes();
    return run;
}

}  // namespace

TEST_CASE("deadlock resolution: head-on obstacles are passed, the barrier is never entered") {
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        for (const double lateral : {0.0, 0.01, -0.02}) {
            const DeadlockRun stuck = runHeadOn(mode, false, lateral);
            const DeadlockRun freed = runHeadOn(mode, true, lateral);
            MESSAGE((mode == safety::BarrierMode::Circular ? std::string("circular") : std::string("elliptical"))
                    << " lateral " << lateral << ": without resolver reached=" << stuck.reached
                    << ", with: reached=" << freed.reached << " in " << freed.timeS << " s, path " << freed.pathM
                    << " m (straight 5.75 m), escapes " << freed.escapes << ", min h1 " << freed.minH1);
            CHECK(freed.reached);
            CHECK(freed.minH1 >= -1e-3);
            CHECK(freed.pathM <= 1.3 * 5.75);
            if (mode == safety::BarrierMode::Circular && lateral == 0.0) {
                CHECK_FALSE(stuck.reached);  // negative control: the paper's filter deadlocks here
            }
        }
    }
}
