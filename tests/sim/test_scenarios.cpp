// SPDX-License-Identifier: MIT
// Closed-loop properties of the paper scenarios, and exact metrics against an analytic oracle.
#include <doctest/doctest.h>

#include <cmath>

#include "sil_support.hpp"

using siltest::load;
using siltest::study;

TEST_CASE("nominal control collides in paper-s1 and paper-s2") {
    for (const char* name : {"paper-s1.toml", "paper-s2.toml"}) {
        CAPTURE(name);
        const sim::StudyResult r = study(load(name), 15, 1);
        const sim::ControllerSummary nominal = sim::summarise(r.controllers[0].trials);
        CHECK(nominal.success == 15);
        CHECK(nominal.minDistanceAll.min < -0.1);
        CHECK(nominal.violationTimeAll.mean > 0.3);
        CHECK(nominal.trialsWithViolation >= 5);
    }
}

TEST_CASE("circular and elliptical CBFs never enter the physical radius over 500 static trials") {
    // paper-s1 has static obstacles (no audio). 500 perturbed layouts, both filters.
    const sim::Scenario s = load("paper-s1.toml");
    const sim::StudyResult r = study(s, 500, 2026);
    for (int c = 1; c <= 2; ++c) {
        const sim::ControllerSummary sum = sim::summarise(r.controllers[static_cast<std::size_t>(c)].trials);
        CAPTURE(c);
        CHECK(sum.trials == 500);
        CHECK(sum.trialsWithViolation == 0);
        CHECK(sum.violationTimeAll.max == 0.0);
        // Deadlocked robots rest on the barrier's zero level to within float32 rounding.
        CHECK(sum.minDistanceAll.min >= -s.metrics.violationToleranceM);
        CHECK(sum.qpInfeasibleSteps == 0);
    }
    // Elliptical succeeds more often than circular (paper: 73 % vs 47 %).
    const int circular = sim::summarise(r.controllers[1].trials).success;
    const int elliptical = sim::summarise(r.controllers[2].trials).success;
    CHECK(elliptical > circular + 25);
}

TEST_CASE("paper-s2 with audio: no physical violation, elliptical beats circular") {
    const sim::StudyResult r = study(load("paper-s2.toml"), 100, 7, 0, sim::DetectorKind::Robust);
    const sim::ControllerSummary circular = sim::summarise(r.controllers[1].trials);
    const sim::ControllerSummary elliptical = sim::summarise(r.controllers[2].trials);
    CHECK(circular.trialsWithViolation == 0);
    CHECK(elliptical.trialsWithViolation == 0);
    CHECK(elliptical.success > circular.success);
}

TEST_CASE("metrics of a head-on nominal run equal an independent 1-D oracle") {
    // No perturbation: the robot drives along y = 2.75 straight through both obstacle centres.
    sim::Scenario s = load("paper-s1.toml");
    s.perturbationFactor = 0.0;
    const std::vector<float> z(1000, 0.0f);
    const sim::TrialMetrics m = sim::runTrial(s, s.obstacles, earshot::safety::BarrierMode::Nominal, z, nullptr);
    // Oracle: v_{k+1} = v_k + 0.1 a_k with a_k = -(v_k - 0.5) (a_k computed in double here), position
    // exact for piecewise-linear v; time inside |x - c| < r found by bisection per tick.
    double x = 1.0;
    double v = 0.0;
    double inside = 0.0;
    int k = 0;
    for (; k < 600; ++k) {
        if (8.0 - x < 0.25) {
            break;
        }
        const double a = -(v - 0.5);
        auto pos = [&](double t) { return x + v * t + 0.5 * a * t * t; };
        for (int i = 0; i < 100000; ++i) {
            const double t = (i + 0.5) * 0.1 / 100000;
            const double p = pos(t);
            if (std::fabs(p - 3.5) < 0.4 || std::fabs(p - 6.0) < 0.4) {
                inside += 0.1 / 100000;
            }
        }
        x = pos(0.1);
        v += 0.1 * a;
    }
    CHECK(m.success);
    CHECK(m.completionTimeS == doctest::Approx(k * 0.1).epsilon(1e-12));
    CHECK(m.pathLengthM == doctest::Approx(x - 1.0).epsilon(1e-5));
    CHECK(m.minSignedDistanceM == doctest::Approx(-0.4).epsilon(1e-4));
    CHECK(m.violationTimeS == doctest::Approx(inside).epsilon(2e-3));
    CHECK(m.wallContacts == 0u);
}

TEST_CASE("wall contacts are counted when a path crosses a wall") {
    sim::Scenario s = load("paper-s1.toml");
    s.obstacles.clear();
    s.walls.push_back({{4.0, 2.0}, {4.0, 3.5}});  // across the straight route
    const std::vector<float> z(1000, 0.0f);
    const sim::TrialMetrics m = sim::runTrial(s, s.obstacles, earshot::safety::BarrierMode::Nominal, z, nullptr);
    CHECK(m.wallContacts == 1u);
    CHECK(m.success);
}

TEST_CASE("deadlock is flagged when the robot stands still before the goal") {
    sim::Scenario s = load("paper-s1.toml");
    s.perturbationFactor = 0.0;  // head-on: the circular CBF stops in front of the first obstacle
    const std::vector<float> z(1000, 0.0f);
    const sim::TrialMetrics m = sim::runTrial(s, s.obstacles, earshot::safety::BarrierMode::Circular, z, nullptr);
    CHECK_FALSE(m.success);
    CHECK(m.deadlock);
    CHECK(m.deadlockStartS > 3.0);
    CHECK(m.finalGoalDistanceM > 4.0);
}
