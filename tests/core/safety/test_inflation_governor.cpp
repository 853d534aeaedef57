// SPDX-License-Identifier: MIT
// Safe (governed) risk inflation, including adversarial jackhammer switching next to obstacles
// at speed, and the governor's rate rules.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/timing/control_period.hpp"
#include "ellipse_reference.hpp"
#include "filter_calls.hpp"
#include "unicycle_reference.hpp"

using earshot::ControlPeriod;
using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

using reference::ellipseH1;

namespace {

struct SwitchingStats {
    double minPhysicalH1 = 1e9;
    double minInflatedH1 = 1e9;
    long infeasible = 0;
    long relaxed = 0;
    long steps = 0;
};

// Obstacles right beside the path, robot at speed, jackhammer toggling adversarially: ON
// whenever the robot is closest to an obstacle, OFF otherwise, plus random flips.
void runAdversarial(bool governed, safety::BarrierMode mode, SwitchingStats& st) {
    std::mt19937_64 rng(governed ? 41 : 42);
    std::uniform_real_distribution<double> u01(0, 1);
    safety::FilterParams params;
    params.nominal.vDesMps = 1.0f;
    params.relax = true;
    params.mode = mode;
    const ControlPeriod period(100000);
    safety::FilterOutputs scratch;
    for (int trial = 0; trial < 40; ++trial) {
        safety::SafetyFilter filter(params, period);
        safety::InflationGovernor governor(safety::GovernorParams{4.0f}, period);
        safety::World world;
        safety::FilterInputs in;
        in.goal = Vec2f(10, 0);
        for (int i = 0; i < 3; ++i) {
            REQUIRE(world.obstacles.push(
                {Vec2f(float(2.5 + 2.5 * i), float((u01(rng) - 0.5) * 1.2)), float(0.3 + 0.2 * u01(rng)), 0.3f}));
        }
        reference::State s{0.0, (u01(rng) - 0.5) * 0.5, 0.0, 0.0};
        float z = 0.0f;
        for (int k = 0; k < 250; ++k) {
            in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
            in.risk = 0.0f;
            in.riskRate = 0.0f;
            const auto probe = support::evaluate(filter, world, in);
            double nearest = 1e9;
            for (int i = 0; i < 3; ++i) nearest = std::min(nearest, double(probe.barriers[i].h1));
            const float detector = (nearest < 1.0 || u01(rng) < 0.2) ? 1.0f : 0.0f;
            if (governed) {
                const auto cmd = governor.update(detector, world, in, filter, scratch);
                in.risk = cmd.risk;
                in.riskRate = cmd.riskRate;
            } else {
                in.risk = detector;  // the paper: r + d_base z, switched instantly
            }
            const auto out = support::step(filter, world, in);
            ++st.steps;
            if (out.status != safety::FilterStatus::Ok) ++st.infeasible;
            if (out.relaxation != safety::Relaxation::None) ++st.relaxed;
            for (int j = 0; j < 100; ++j) {
                s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                const double zNow = in.risk + in.riskRate * 0.001 * (j + 1);
                for (int i = 0; i < 3; ++i) {
                    const auto& o = world.obstacles[i];
                    const auto& b = out.barriers[i];
                    const double delta = o.dBaseM * zNow;
                    const double major = mode == safety::BarrierMode::Elliptical ? 1.8 * o.radiusM : o.radiusM;
                    st.minPhysicalH1 =
                        std::min(st.minPhysicalH1, ellipseH1(o.center, major, o.radiusM, b.phiRad, s.x, s.y));
                    st.minInflatedH1 = std::min(
                        st.minInflatedH1, ellipseH1(o.center, major + delta, o.radiusM + delta, b.phiRad, s.x, s.y));
                }
            }
            z = in.risk;
        }
        (void)z;
    }
}

}  // namespace

TEST_CASE("governed inflation under adversarial switching: never infeasible, never inside a margin") {
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        SwitchingStats governed;
        runAdversarial(true, mode, governed);
        SwitchingStats instant;
        runAdversarial(false, mode, instant);
        const std::string name = mode == safety::BarrierMode::Circular ? "circular" : "elliptical";
        MESSAGE(name << " governed: min h1 physical " << governed.minPhysicalH1 << ", inflated "
                     << governed.minInflatedH1 << ", infeasible " << governed.infeasible << ", relaxed "
                     << governed.relaxed << " of " << governed.steps);
        MESSAGE(name << " instant (paper): min h1 physical " << instant.minPhysicalH1 << ", inflated "
                     << instant.minInflatedH1 << ", infeasible " << instant.infeasible << ", relaxed "
                     << instant.relaxed << " of " << instant.steps);
        CHECK(governed.minPhysicalH1 >= -1e-3);
        CHECK(governed.minInflatedH1 >= -1e-3);
        CHECK(governed.infeasible == 0);
        CHECK(governed.relaxed == 0);
        // Negative control: switching the margin instantly does put the robot inside it.
        CHECK(instant.minInflatedH1 < -0.05);
    }
}

TEST_CASE("governor: NaN target assumes risk, shrinking is immediate-rate, growth bounded") {
    safety::SafetyFilter filter;
    safety::InflationGovernor governor(safety::GovernorParams{2.0f}, ControlPeriod(100000));
    const safety::World world;  // no obstacles: growth always safe
    safety::FilterInputs in;
    in.goal = Vec2f(5, 0);
    safety::FilterOutputs scratch;
    auto cmd = governor.update(1.0f, world, in, filter, scratch);
    CHECK(cmd.risk == 0.0f);
    CHECK(cmd.riskRate == doctest::Approx(2.0));
    cmd = governor.update(NAN, world, in, filter, scratch);
    CHECK(cmd.risk == doctest::Approx(0.2));
    for (int k = 0; k < 10; ++k) cmd = governor.update(1.0f, world, in, filter, scratch);
    CHECK(governor.risk() == doctest::Approx(1.0));
    cmd = governor.update(0.0f, world, in, filter, scratch);
    CHECK(cmd.riskRate == doctest::Approx(-2.0));
    CHECK(governor.risk() == doctest::Approx(0.8));
}
