// SPDX-License-Identifier: MIT
// The external-nominal mode in the SIL: a scripted planner that drives straight at each
// waypoint, blind to the obstacles, gives the nominal command, and the filter keeps the robot
// safe. The planner alone collides (so the checks can fail), a planner outage brakes the robot
// and the trial resumes when commands return.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sil_support.hpp"
#include "sim/controllers.hpp"
#include "sim/scenario.hpp"

namespace {

/// A paper scenario with the planner in front of the filter.
sim::Scenario external(const char* name, const std::string& extra = "") {
    sim::Scenario base = siltest::load(name);
    std::ifstream in(base.path);
    std::ostringstream text;
    text << in.rdbuf() << "\n[nominal]\nsource = \"external\"\n" << extra;
    sim::Scenario s;
    std::string error;
    const bool ok = sim::parseScenario(text.str(), base.path, s, error);
    INFO(error);
    REQUIRE(ok);
    return s;
}

int trialsWithViolation(const sim::ControllerResults& c) {
    int n = 0;
    for (const sim::TrialMetrics& t : c.trials) n += t.violationTimeS > 0.0 ? 1 : 0;
    return n;
}

}  // namespace

TEST_CASE("external nominal SIL: the blind planner collides alone and never through the filter") {
    for (const char* name : {"paper-s1.toml", "paper-s2.toml"}) {
        CAPTURE(name);
        const sim::Scenario s = external(name);
        REQUIRE(s.nominal.external);
        // nominal, circular, elliptical, circular-plus, elliptical-plus
        const sim::StudyResult r = siltest::study(s, 40, 3, 2, sim::DetectorKind::Paper, 1, 1, {0, 1, 2, 3, 4});
        REQUIRE(r.controllers.size() == 5);
        CHECK(trialsWithViolation(r.controllers[0]) >= 15);  // the planner's own command hits obstacles
        for (std::size_t c = 1; c < 5; ++c) {
            CAPTURE(c);
            for (const sim::TrialMetrics& t : r.controllers[c].trials) {
                CHECK(t.violationTimeS == 0.0);
                CHECK(t.minSignedDistanceM >= -1e-6);
                CHECK(t.invalidInputSteps == 0u);
                CHECK(t.commandLostTicks == 0u);  // the planner never went quiet
                if (c >= 3) {
                    // The beyond-paper controllers also hold the inflated margins and the walls.
                    CHECK(t.violationTimeInflatedS == 0.0);
                    CHECK(t.wallContacts == 0u);
                }
            }
        }
    }
}

TEST_CASE("external nominal SIL: a planner outage brakes the robot, counted, and it resumes after") {
    // One free leg, no obstacles on it: the outage alone decides the timing.
    const std::string free = R"(
name = "free-leg"
[arena]
width_m = 12.0
height_m = 4.0
[start]
position = [1.0, 2.0]
[route]
waypoints = [[10.0, 2.0]]
time_limit_s = 60.0
)";
    for (const char* controller : {"circular", "circular-plus"}) {
        CAPTURE(controller);
        auto run = [&](const std::string& nominal) {
            sim::Scenario s;
            std::string error;
            REQUIRE(sim::parseScenario(free + "[nominal]\nsource = \"external\"\n" + nominal, "free.toml", s, error));
            std::vector<float> z(static_cast<std::size_t>(sim::tickBudget(s) + 1), 0.0f);
            const int index = sim::findController(controller);
            REQUIRE(index >= 0);
            return sim::runTrial(s, s.obstacles, sim::kControllers[static_cast<std::size_t>(index)], z, {}, nullptr);
        };
        const sim::TrialMetrics plain = run("");
        const sim::TrialMetrics outage = run("outages = [[4.0, 7.0]]\ncommand_timeout_s = 0.25\n");
        CHECK(plain.success);
        CHECK(outage.success);
        CHECK(plain.commandLostTicks == 0u);
        // Silent from 4.0 s; stale once 0.25 s old (the last command came at 3.9 s): ticks from
        // 4.2 s to 7.0 s brake, 28 of them (the first command after the outage comes at 7.0 s).
        CHECK(outage.commandLostTicks >= 27u);
        CHECK(outage.commandLostTicks <= 29u);
        // Braked to a stop and restarted: slower by about the outage, not much more.
        CHECK(outage.completionTimeS > plain.completionTimeS + 2.5);
        CHECK(outage.completionTimeS < plain.completionTimeS + 4.5);
    }
}
