// SPDX-License-Identifier: MIT
// Routes in the loop (software in the loop, "-plus" controllers): an enclosed goal ends as
// unreachable within 30 s, stopped and without a violation; on_unreachable = "skip" gives up an
// enclosed middle waypoint and reaches the last; a bad on_unreachable is a one-line error naming
// the file and the key; the JSON summary carries the unreachable fields and reads back.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/controllers.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/summary.hpp"
#include "sim/trial.hpp"

namespace {

/// A 12 m x 10 m room with a ring of overlapping discs around (8, 5) and the given route table.
std::string site(const std::string& route) {
    std::string s =
        "name = \"enclosed\"\n[arena]\nwidth_m = 12.0\nheight_m = 10.0\n[start]\nposition = [1.5, 1.5]\n"
        "[perturbation]\ncenter_factor = 0.0\n";
    for (int k = 0; k < 12; ++k) {  // centres 0.78 m apart, keep-outs 0.4 m each: closed
        const double a = 2.0 * 3.14159265358979323846 * k / 12.0;
        s += "[[obstacles]]\ncenter = [" + std::to_string(8.0 + 1.5 * std::cos(a)) + ", " +
             std::to_string(5.0 + 1.5 * std::sin(a)) + "]\nradius_m = 0.3\nd_base_m = 0.1\n";
    }
    return s + route;
}

sim::Scenario parse(const std::string& text) {
    sim::Scenario s;
    std::string error;
    const bool ok = sim::parseScenario(text, "/tmp/route-in-loop.toml", s, error);
    INFO(error);
    REQUIRE(ok);
    return s;
}

sim::TrialMetrics run(const sim::Scenario& s, const char* controller) {
    const int c = sim::findController(controller);
    REQUIRE(c >= 0);
    const std::vector<float> z(static_cast<std::size_t>(sim::tickBudget(s)) + 2, 0.0f);
    return sim::runTrial(s, s.obstacles, sim::kControllers[static_cast<std::size_t>(c)], z, {}, nullptr);
}

}  // namespace

TEST_CASE("in the loop: an enclosed goal ends as unreachable within 30 s, stopped, no violation") {
    const sim::Scenario s = parse(site("[route]\nwaypoints = [[8.1, 4.9]]\ntime_limit_s = 60.0\n"));
    CHECK(s.onUnreachable == sim::UnreachablePolicy::Stop);
    for (const char* controller : {"circular-plus", "elliptical-plus"}) {
        const sim::TrialMetrics m = run(s, controller);
        const std::string name(controller);
        CAPTURE(name);
        CHECK(m.unreachable);
        CHECK(m.unreachableAtS >= 0.0);
        CHECK(m.unreachableAtS <= 30.0);
        CHECK(m.completionTimeS <= 30.0);  // the trial ended there, not at the time limit
        CHECK_FALSE(m.success);
        CHECK(m.waypointsSkipped == 0);
        CHECK(m.violationTimeS == 0.0);
        CHECK(m.minSignedDistanceM > 0.0);
        CHECK(m.wallContacts == 0u);
        CHECK(m.finalGoalDistanceM > 1.0);  // stayed outside the ring
        MESSAGE(std::string(controller) << ": unreachable at " << m.unreachableAtS << " s, ended at "
                                        << m.completionTimeS << " s, path " << m.pathLengthM << " m");
    }
}

TEST_CASE("in the loop: skip gives up an enclosed middle waypoint and reaches the last") {
    const sim::Scenario s =
        parse(site("[route]\nwaypoints = [[3.0, 8.0], [8.1, 4.9], [11.0, 1.5]]\ntime_limit_s = 90.0\n"
                   "on_unreachable = \"skip\"\nclearance_m = 0.1\n"));
    CHECK(s.onUnreachable == sim::UnreachablePolicy::Skip);
    for (const char* controller : {"circular-plus", "elliptical-plus"}) {
        const sim::TrialMetrics m = run(s, controller);
        const std::string name(controller);
        CAPTURE(name);
        CHECK(m.unreachable);
        CHECK(m.waypointsSkipped == 1);
        CHECK_FALSE(m.success);  // a waypoint was given up
        CHECK(m.waypointsReached == 3);
        CHECK(m.finalGoalDistanceM <= s.reachToleranceM + 1e-9);
        // The trial ends when the last waypoint is reached (about 35 s here), not at the limit.
        CHECK(m.completionTimeS < 60.0);
        CHECK(m.violationTimeS == 0.0);
        CHECK(m.wallContacts == 0u);
        MESSAGE(std::string(controller) << ": skipped " << m.waypointsSkipped << ", done at " << m.completionTimeS
                                        << " s, path " << m.pathLengthM << " m");
    }
}

TEST_CASE("scenario: a bad on_unreachable is a one-line error naming the file and the key") {
    sim::Scenario s;
    std::string error;
    CHECK_FALSE(sim::parseScenario("[route]\nwaypoints = [[1.0, 2.0]]\non_unreachable = \"wait\"\n", "/tmp/bad.toml", s,
                                   error));
    CHECK(error.find('\n') == std::string::npos);
    CHECK(error.rfind("/tmp/bad.toml:", 0) == 0);
    CHECK(error.find("route.on_unreachable") != std::string::npos);
    CHECK(error.find("wait") != std::string::npos);
    error.clear();
    CHECK_FALSE(
        sim::parseScenario("[route]\nwaypoints = [[1.0, 2.0]]\non_unreachable = 1\n", "/tmp/bad.toml", s, error));
    CHECK(error.rfind("/tmp/bad.toml:3:", 0) == 0);
    CHECK(error.find("route.on_unreachable") != std::string::npos);
    error.clear();
    CHECK_FALSE(
        sim::parseScenario("[route]\nwaypoints = [[1.0, 2.0]]\nclearance_m = -0.1\n", "/tmp/bad.toml", s, error));
    CHECK(error.rfind("/tmp/bad.toml:", 0) == 0);
    CHECK(error.find("route.clearance_m") != std::string::npos);
}

TEST_CASE("JSON summary: unreachable, unreachable_at_s and waypoints_skipped per trial, and read back") {
    const sim::Scenario s =
        parse(site("[route]\nwaypoints = [[3.0, 8.0], [8.1, 4.9], [11.0, 1.5]]\ntime_limit_s = 90.0\non_unreachable = "
                   "\"skip\"\n"));
    sim::RiskTimeline risk;
    std::string error;
    REQUIRE(sim::buildRiskTimeline(s, sim::DetectorKind::Paper, sim::tickBudget(s), sim::periodUs(s), "", risk, error));
    sim::StudyOptions o;
    o.trials = 2;
    o.seed = 3;
    o.jobs = 1;
    o.controllers = {sim::findController("nominal"), sim::findController("circular-plus")};
    sim::StudyResult r;
    REQUIRE(sim::runStudy(s, risk, o, r, error));
    const std::string json = sim::toJson(r);
    CHECK(json.find("\"unreachable\"") != std::string::npos);
    CHECK(json.find("\"unreachable_at_s\"") != std::string::npos);
    CHECK(json.find("\"waypoints_skipped\"") != std::string::npos);
    sim::StudyResult back;
    REQUIRE(sim::fromJson(json, back, error));
    REQUIRE(back.controllers.size() == r.controllers.size());
    for (std::size_t c = 0; c < r.controllers.size(); ++c) {
        REQUIRE(back.controllers[c].trials.size() == r.controllers[c].trials.size());
        for (std::size_t t = 0; t < r.controllers[c].trials.size(); ++t) {
            const sim::TrialMetrics& a = r.controllers[c].trials[t];
            const sim::TrialMetrics& b = back.controllers[c].trials[t];
            CHECK(a.unreachable == b.unreachable);
            CHECK(a.unreachableAtS == doctest::Approx(b.unreachableAtS));
            CHECK(a.waypointsSkipped == b.waypointsSkipped);
        }
    }
    // The nominal controller plans nothing; circular-plus skipped the middle waypoint.
    CHECK_FALSE(r.controllers[0].trials[0].unreachable);
    CHECK(r.controllers[1].trials[0].unreachable);
    CHECK(r.controllers[1].trials[0].waypointsSkipped == 1);
    CHECK(sim::summarise(r.controllers[1].trials).unreachable == 2);
    CHECK(sim::summarise(back.controllers[1].trials).unreachable == 2);
}
