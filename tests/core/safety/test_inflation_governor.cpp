// SPDX-License-Identifier: MIT
// Beyond the paper: walls as barriers, the relaxation chain and safe (governed) risk inflation,
// including adversarial jackhammer switching next to obstacles at speed.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/safety_filter.hpp"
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

double ellipseH1(const Vec2f& c, double A, double B, double phi, double x, double y) {
    const double dx = x - c.x(), dy = y - c.y();
    const double u = (std::cos(phi) * dx + std::sin(phi) * dy) / A;
    const double w = (-std::sin(phi) * dx + std::cos(phi) * dy) / B;
    return u * u + w * w - 1.0;
}

}  // namespace

TEST_CASE("walls are barriers: a robot aimed through a wall never crosses it") {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> u01(0, 1);
    double minClearance = 1e9;
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        for (int trial = 0; trial < 40; ++trial) {
            safety::SafetyFilter filter;
            safety::FilterInputs in;
            in.mode = mode;
            // A 4 m x 3 m room; the goal lies outside it, beyond a wall.
            const float c = 0.15f;
            in.wallCount = 4;
            in.walls[0] = {Vec2f(0, 0), Vec2f(4, 0), c};
            in.walls[1] = {Vec2f(4, 0), Vec2f(4, 3), c};
            in.walls[2] = {Vec2f(4, 3), Vec2f(0, 3), c};
            in.walls[3] = {Vec2f(0, 3), Vec2f(0, 0), c};
            in.goal = Vec2f(float(-2 + 8 * u01(rng)), trial % 2 ? -2.0f : 5.0f);
            reference::State s{0.5 + 3 * u01(rng), 0.5 + 2 * u01(rng), 0.0, 2 * M_PI * u01(rng)};
            for (int k = 0; k < 300; ++k) {
                in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
                const auto out = filter.step(in);
                REQUIRE(out.status == safety::FilterStatus::Ok);
                for (int j = 0; j < 100; ++j) {
                    s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                    for (int w = 0; w < in.wallCount; ++w) {
                        minClearance = std::min(minClearance, segmentDistance(in.walls[static_cast<unsigned>(w)], s.x, s.y));
                    }
                }
            }
        }
    }
    MESSAGE("minimum distance to a wall: " << minClearance << " m (clearance 0.15 m)");
    CHECK(minClearance >= 0.15 - 1e-4);
}

TEST_CASE("relaxation chain: an abrupt inflation is scaled back instead of failing") {
    safety::FilterParams params;
    safety::FilterInputs in;
    in.mode = safety::BarrierMode::Circular;
    in.goal = Vec2f(5, 0);
    in.obstacleCount = 1;
    in.obstacles[0] = {Vec2f(1.0f, 0.0f), 0.4f, 0.5f};
    in.state = UnicycleState{0.35f, 0.0f, 0.5f, 0.0f};  // 0.25 m outside the physical radius, closing
    in.risk = 1.0f;                                      // margin suddenly 0.5 m: robot inside it

    safety::SafetyFilter paperFilter(params);
    const auto paper = paperFilter.step(in);
    CHECK(paper.status == safety::FilterStatus::Infeasible);

    params.relax = true;
    safety::SafetyFilter relaxed(params);
    const auto out = relaxed.step(in);
    CHECK(out.status == safety::FilterStatus::Ok);
    CHECK(out.relaxation == safety::Relaxation::InflationScaled);
    CHECK(out.inflationScale >= 0.0f);
    CHECK(out.inflationScale < 1.0f);
    CHECK(relaxed.faults().inflationScaled == 1);
    // The command satisfies the physical-radius barrier (recomputed without inflation).
    auto physicalIn = in;
    physicalIn.risk = 0.0f;
    const auto phys = relaxed.evaluate(physicalIn);
    const auto& row = phys.barriers[0];
    CHECK(row.lgH2.dot(out.u) >= row.rhs - 1e-4f);
    // ... and the scaled margin reported is the one enforced.
    CHECK(out.barriers[0].semiMinorM == doctest::Approx(0.4 + 0.5 * out.inflationScale).epsilon(1e-5));
}

TEST_CASE("relaxation chain, last level: physically infeasible rows are dropped, least critical first") {
    safety::FilterParams params;
    params.relax = true;
    safety::SafetyFilter filter(params);
    safety::FilterInputs in;
    in.mode = safety::BarrierMode::Circular;
    in.state = UnicycleState{0, 0, 0.0f, 0};
    in.goal = Vec2f(5, 0);
    in.obstacleCount = 2;
    in.obstacles[0] = {Vec2f(-0.3f, 0.0f), 0.5f, 0.1f};
    in.obstacles[1] = {Vec2f(0.25f, 0.0f), 0.5f, 0.1f};
    in.risk = 1.0f;
    const auto out = filter.step(in);
    CHECK(out.status == safety::FilterStatus::Infeasible);
    CHECK(out.relaxation == safety::Relaxation::RowsDropped);
    CHECK(out.inflationScale == 0.0f);
    CHECK(out.barriers[0].dropped);
    CHECK_FALSE(out.barriers[1].dropped);
}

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
    for (int trial = 0; trial < 40; ++trial) {
        safety::SafetyFilter filter(params);
        safety::InflationGovernor governor(safety::GovernorParams{4.0f, params.dtS});
        safety::FilterInputs in;
        in.mode = mode;
        in.goal = Vec2f(10, 0);
        in.obstacleCount = 3;
        for (int i = 0; i < 3; ++i) {
            in.obstacles[static_cast<unsigned>(i)] = {Vec2f(float(2.5 + 2.5 * i), float((u01(rng) - 0.5) * 1.2)),
                                                      float(0.3 + 0.2 * u01(rng)), 0.3f};
        }
        reference::State s{0.0, (u01(rng) - 0.5) * 0.5, 0.0, 0.0};
        float z = 0.0f;
        for (int k = 0; k < 250; ++k) {
            in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
            in.risk = 0.0f;
            in.riskRate = 0.0f;
            const auto probe = filter.evaluate(in);
            double nearest = 1e9;
            for (int i = 0; i < 3; ++i) nearest = std::min(nearest, double(probe.barriers[static_cast<unsigned>(i)].h1));
            const float detector = (nearest < 1.0 || u01(rng) < 0.2) ? 1.0f : 0.0f;
            if (governed) {
                const auto cmd = governor.update(detector, in, filter);
                in.risk = cmd.risk;
                in.riskRate = cmd.riskRate;
            } else {
                in.risk = detector;  // the paper: r + d_base z, switched instantly
            }
            const auto out = filter.step(in);
            ++st.steps;
            if (out.status != safety::FilterStatus::Ok) ++st.infeasible;
            if (out.relaxation != safety::Relaxation::None) ++st.relaxed;
            for (int j = 0; j < 100; ++j) {
                s = reference::rk4Step(s, out.u.x(), out.u.y(), 0.001);
                const double zNow = in.risk + in.riskRate * 0.001 * (j + 1);
                for (int i = 0; i < 3; ++i) {
                    const auto& o = in.obstacles[static_cast<unsigned>(i)];
                    const auto& b = out.barriers[static_cast<unsigned>(i)];
                    const double delta = o.dBaseM * zNow;
                    const double major = mode == safety::BarrierMode::Elliptical ? 1.8 * o.radiusM : o.radiusM;
                    st.minPhysicalH1 = std::min(st.minPhysicalH1, ellipseH1(o.center, major, o.radiusM, b.phiRad, s.x, s.y));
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
    safety::InflationGovernor governor(safety::GovernorParams{2.0f, 0.1f});
    safety::FilterInputs in;
    in.goal = Vec2f(5, 0);  // no obstacles: growth always safe
    auto cmd = governor.update(1.0f, in, filter);
    CHECK(cmd.risk == 0.0f);
    CHECK(cmd.riskRate == doctest::Approx(2.0));
    cmd = governor.update(NAN, in, filter);
    CHECK(cmd.risk == doctest::Approx(0.2));
    for (int k = 0; k < 10; ++k) cmd = governor.update(1.0f, in, filter);
    CHECK(governor.risk() == doctest::Approx(1.0));
    cmd = governor.update(0.0f, in, filter);
    CHECK(cmd.riskRate == doctest::Approx(-2.0));
    CHECK(governor.risk() == doctest::Approx(0.8));
}

#include "earshot/safety/deadlock_resolver.hpp"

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
    safety::SafetyFilter filter;
    safety::DeadlockResolver resolver;
    safety::FilterInputs in;
    in.mode = mode;
    in.obstacleCount = 1;
    in.obstacles[0] = {Vec2f(3.0f, float(lateral)), 0.5f, 0.0f};
    const Vec2f waypoint(6.0f, 0.0f);
    reference::State s{0.0, 0.0, 0.0, 0.0};
    safety::FilterOutputs previous;
    DeadlockRun run;
    for (int k = 0; k < 600; ++k) {
        in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
        in.goal = waypoint;
        if (resolve) {
            in.steerTarget = resolver.update(in, previous, 0.25f);
            in.steerOverride = resolver.escaping();
        }
        const auto out = filter.step(in);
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

#include <algorithm>
#include <vector>

#include "earshot/safety/obstacle_selection.hpp"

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
        safety::FilterInputs in;
        const int left = safety::selectMostCritical(all.data(), n, s, risk, in);
        CHECK(left == std::max(0, n - safety::kMaxObstacles));
        CHECK(in.obstacleCount == std::min(n, safety::kMaxObstacles));
        // Oracle: sort all by h1 in double and compare the kept set's worst with the dropped best.
        std::vector<double> h;
        for (const auto& o : all) {
            const double r = o.radiusM + o.dBaseM * risk;
            h.push_back((std::pow(s.x - o.center.x(), 2) + std::pow(s.y - o.center.y(), 2)) / (r * r) - 1);
        }
        std::sort(h.begin(), h.end());
        double keptWorst = -1e9;
        for (int i = 0; i < in.obstacleCount; ++i) {
            const auto& o = in.obstacles[static_cast<unsigned>(i)];
            const double r = o.radiusM + o.dBaseM * risk;
            keptWorst = std::max(keptWorst, (std::pow(s.x - o.center.x(), 2) + std::pow(s.y - o.center.y(), 2)) / (r * r) - 1);
        }
        CHECK(keptWorst == doctest::Approx(h[static_cast<std::size_t>(in.obstacleCount - 1)]).epsilon(1e-4));
    }
    // A bad obstacle is never the one left out (the filter must see it and brake).
    std::vector<safety::Obstacle> all(20, safety::Obstacle{Vec2f(5, 5), 0.3f, 0.0f});
    all[19].radiusM = NAN;
    safety::FilterInputs in;
    (void)safety::selectMostCritical(all.data(), 20, UnicycleState{0, 0, 0, 0}, 0.0f, in);
    CHECK(std::isnan(in.obstacles[0].radiusM));
    safety::SafetyFilter filter;
    CHECK(filter.step(in).status == safety::FilterStatus::InvalidInput);
}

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
        safety::SafetyFilter filter(params);
        safety::FilterInputs in;
        const bool ellipse = trial % 2 != 0;
        in.mode = ellipse ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
        in.obstacleCount = 1;
        const float r = 0.4f, d = 0.3f;
        in.obstacles[0] = {Vec2f(0, 0), r, d};
        in.risk = 1.0f;
        const double a2 = 2 * M_PI * u01(rng);
        in.goal = Vec2f(float(4 * std::cos(a2)), float(4 * std::sin(a2)));
        const double A = ellipse ? 1.8 * r + d : r + d, B = r + d;
        auto marginH1 = [&](double x, double y) { return ellipseH1(Vec2f(0, 0), A, B, a2, x, y); };
        auto physicalH1 = [&](double x, double y) { return ellipseH1(Vec2f(0, 0), ellipse ? 1.8 * r : r, r, a2, x, y); };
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
            const auto out = filter.step(in);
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
