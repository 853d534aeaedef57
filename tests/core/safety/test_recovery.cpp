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

TEST_CASE("a robot inside its ellipse near the obstacle never enters the physical radius on its way out") {
    // The goal-aligned ellipse can turn onto the robot (a new aim) where the robot stands just
    // outside the obstacle's physical circle. Recovery follows the ellipse's gradient, which is
    // not radial; the guard row (the physical circle) must keep the obstacle out. Checked against
    // the circle itself along an RK4 path at 1 ms.
    std::mt19937_64 rng(67);
    std::uniform_real_distribution<double> u01(0, 1);
    safety::FilterParams params;
    params.relax = true;
    params.mode = safety::BarrierMode::Elliptical;
    params.aspect = 2.5f;
    const int trials = 300;
    double worst = 1e9;
    for (int trial = 0; trial < trials; ++trial) {
        safety::SafetyFilter filter(params);
        safety::World world;
        safety::FilterInputs in;
        const float r = 0.3f + 0.4f * float(u01(rng)), d = 0.3f * float(u01(rng));
        REQUIRE(world.obstacles.push({Vec2f(0, 0), r, d}));
        in.risk = u01(rng) < 0.5 ? 1.0f : 0.0f;
        const double a2 = 2 * M_PI * u01(rng);
        in.goal = Vec2f(float(6 * std::cos(a2)), float(6 * std::sin(a2)));
        const double A = 2.5 * r + d * in.risk, B = r + d * in.risk;
        // Start inside the ellipse, 2-30 mm outside the physical circle, any heading, at rest or
        // moving, inside the circle's backstepped safe set (h2 = c1 h1 + dh1/dt >= 0: a robot
        // that cannot stop short of the circle is outside any guarantee).
        reference::State s{};
        auto circleH2 = [&](const reference::State& q) {
            const double h1 = (q.x * q.x + q.y * q.y) / (double(r) * r) - 1.0;
            const double rate = 2.0 * (q.x * std::cos(q.th) + q.y * std::sin(q.th)) * q.v / (double(r) * r);
            return params.c1 * h1 + rate;
        };
        do {
            const double ang = 2 * M_PI * u01(rng), dist = r + 0.002 + 0.028 * u01(rng);
            s = {dist * std::cos(ang), dist * std::sin(ang), 0.0, 2 * M_PI * u01(rng)};
            s.v = trial % 2 == 0 ? 0.0 : 0.3 * u01(rng);
        } while (!(ellipseH1(Vec2f(0, 0), A, B, a2, s.x, s.y) < -0.02 && circleH2(s) >= 0.0));
        double minGap = 1e9;
        for (int k = 0; k < 100; ++k) {
            in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
            const auto out = support::step(filter, world, in);
            REQUIRE(out.status != safety::FilterStatus::InvalidInput);
            for (int j = 0; j < 100; ++j) {
                s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                minGap = std::min(minGap, std::hypot(s.x, s.y) - r);
            }
        }
        INFO("trial " << trial << " r " << r << " d " << d);
        CHECK(minGap > -1e-3);  // the zero-order hold's drift along a barrier (docs/safety.md)
        worst = std::min(worst, minGap);
    }
    MESSAGE("closest approach to the physical radius over " << trials << " starts: " << worst << " m");
}
