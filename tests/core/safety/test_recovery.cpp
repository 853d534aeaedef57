// SPDX-License-Identifier: MIT
// Recovery: a robot that starts inside an inflated margin moves away from it, never toward.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earshot/safety/safety_filter.hpp"
#include "ellipse_reference.hpp"
#include "filter_calls.hpp"
#include "unicycle_reference.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

using reference::ellipseH1;

TEST_CASE("a robot that starts inside an inflated margin moves away from it, never toward") {
    // "Away" is measured by h1 of the margin it is inside (the full inflated circle or
    // goal-aligned ellipse), which must never decrease beyond the momentum allowance.
    std::mt19937_64 rng(61);
    std::uniform_real_distribution<double> u01(0, 1);
    safety::FilterParams params;
    params.relax = true;
    int exited = 0;
    const int trials = 200;
    for (int trial = 0; trial < trials; ++trial) {
        const bool ellipse = trial % 2 != 0;
        params.mode = ellipse ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
        safety::SafetyFilter filter(params);
        safety::World world;
        safety::FilterInputs in;
        const float r = 0.4f, d = 0.3f;
        REQUIRE(world.obstacles.push({Vec2f(0, 0), r, d}));
        in.risk = 1.0f;
        const double a2 = 2 * M_PI * u01(rng);
        in.goal = Vec2f(float(4 * std::cos(a2)), float(4 * std::sin(a2)));
        const double A = ellipse ? 1.8 * r + d : r + d, B = r + d;
        auto marginH1 = [&](double x, double y) { return ellipseH1(Vec2f(0, 0), A, B, a2, x, y); };
        auto physicalH1 = [&](double x, double y) {
            return ellipseH1(Vec2f(0, 0), ellipse ? 1.8 * r : r, r, a2, x, y);
        };
        // Start inside the margin, outside the physical barrier, at rest or moving (any heading).
        reference::State s{};
        do {
            const double ang = 2 * M_PI * u01(rng), dist = (ellipse ? 1.8 * r + d : r + d) * u01(rng);
            s = {dist * std::cos(ang), dist * std::sin(ang), 0.0, 2 * M_PI * u01(rng)};
        } while (!(marginH1(s.x, s.y) < -0.02 && physicalH1(s.x, s.y) > 0.02));
        s.v = trial < trials / 2 ? 0.0 : 0.3 * u01(rng);
        const double startH1 = marginH1(s.x, s.y);
        const double v0 = s.v;
        double minH1 = startH1, minPhysical = 1e9;
        for (int k = 0; k < 150; ++k) {
            in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
            const auto out = support::step(filter, world, in);
            REQUIRE(out.status != safety::FilterStatus::InvalidInput);
            for (int j = 0; j < 100; ++j) {
                s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                minH1 = std::min(minH1, marginH1(s.x, s.y));
                minPhysical = std::min(minPhysical, physicalH1(s.x, s.y));
            }
        }
        // Momentum allowance: the recovery stops the robot within one tick (a = -v/dt, saturated
        // at a_max), so the stopping distance is v0 dt / 2 (v0^2 / 2 a_max above a_max dt), times
        // the largest |grad h1| inside the margin (2 A / B^2), plus 1e-3 for the zero-order hold.
        const double stop = v0 <= 2.5 * 0.1 ? v0 * 0.1 / 2 : v0 * v0 / (2 * 2.5);
        const double allowance = stop * 2.0 * A / (B * B) + 1e-3;
        INFO("trial " << trial << (ellipse ? " ellipse" : " circle") << " v0 " << v0 << " start h1 " << startH1);
        CHECK(minH1 >= startH1 - allowance);
        CHECK(minPhysical > 0.0);
        if (marginH1(s.x, s.y) >= -1e-3) ++exited;
    }
    MESSAGE(exited << "/" << trials << " left the inflated margin within 15 s");
    CHECK(exited >= trials * 9 / 10);
}
