// SPDX-License-Identifier: MIT
// The loop on the MuJoCo robot with imperfect sensing and a lagging drive: the robust margin is
// what keeps a -plus controller out of contact (a site where it touches without the margin),
// the paper scenario runs without contact, and [plant] / [imperfections] / [robust] errors are
// one line naming the file and the key.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <string>

#include "sim/controllers.hpp"
#include "sim/loop_config.hpp"
#include "sim/scenario.hpp"
#include "sim/trial.hpp"
#include "sites.hpp"

namespace {

const sim::ControllerSpec& controller(const char* name) {
    return sim::kControllers[static_cast<std::size_t>(sim::findController(name))];
}

/// robust: the estimate and the margin; margin false keeps the estimate and drops the margin.
sim::TrialMetrics runSite(std::uint64_t seed, bool robust, bool margin, const char* name) {
    sweep::SiteOptions options;
    options.plant = sim::PlantModel::Mujoco;
    options.imperfect = true;
    options.robust = robust;
    sweep::Site site = sweep::makeSite(options, seed);
    site.scenario.robust.margin = margin;
    return sim::runTrial(site.scenario, site.scenario.obstacles, controller(name), site.zAtTick, {}, nullptr, seed);
}

std::string parseError(const std::string& text) {
    sim::Scenario s;
    std::string error;
    CHECK_FALSE(sim::parseScenario(text, "robot.toml", s, error));
    return error;
}

const char* kBase = R"(
[[obstacles]]
center = [3.0, 1.0]
radius_m = 0.3
[route]
waypoints = [[6.0, 1.0]]
)";

}  // namespace

TEST_CASE("MuJoCo plant: without the robust margin a -plus controller touches, with it it does not") {
    // Found by `earshot-sweep sites --plant mujoco --imperfect --no-robust` (docs/plant.md):
    // the deepest contact of the first 400 sites.
    const std::uint64_t seed = 14738220001615421785ull;
    for (const char* name : {"circular-plus", "elliptical-plus"}) {
        CAPTURE(name);
        const sim::TrialMetrics without = runSite(seed, false, false, name);
        CHECK(without.contacts > 0);
        CHECK(without.contactDepthMaxM > 0.005);
        CHECK(without.robustMarginM == 0.0);
        const sim::TrialMetrics estimateOnly = runSite(seed, true, false, name);
        CHECK(estimateOnly.contacts > 0);  // the estimate alone does not keep it clear
        CHECK(estimateOnly.robustMarginM == 0.0);
        const sim::TrialMetrics with = runSite(seed, true, true, name);
        CHECK(with.contacts == 0);
        CHECK(with.violationTimeS == 0.0);
        CHECK(with.robustMarginM > 0.05);
    }
}

TEST_CASE("MuJoCo plant: the paper's scenario 2 with drawn imperfections, no contact for -plus") {
    sim::Scenario s;
    std::string error;
    REQUIRE(sim::loadScenario(std::string(EARSHOT_SCENARIO_DIR) + "/paper-s2-mujoco.toml", s, error));
    REQUIRE(s.plant == sim::PlantModel::Mujoco);
    REQUIRE(s.imperfections.any());
    for (int trial = 0; trial < 6; ++trial) {
        const std::uint64_t seed = 1000u + static_cast<std::uint64_t>(trial);
        const std::vector<sim::ObstacleSpec> obstacles = sim::perturbObstacles(s, seed);
        const std::vector<float> z(static_cast<std::size_t>(sim::tickBudget(s)) + 1, trial % 2 == 0 ? 1.0f : 0.0f);
        for (const char* name : {"circular-plus", "elliptical-plus"}) {
            CAPTURE(name);
            CAPTURE(trial);
            const sim::TrialMetrics m = sim::runTrial(s, obstacles, controller(name), z, {}, nullptr, seed);
            CHECK(m.success);
            CHECK(m.contacts == 0);
            CHECK(m.violationTimeS == 0.0);
            CHECK(m.wallContacts == 0);
        }
    }
}

TEST_CASE("scenario: [plant], [imperfections] and [robust] errors name the file and the key") {
    const std::string base = kBase;
    CHECK(parseError(base + "[plant]\nmodel = \"bullet\"\n").find("plant.model must be") != std::string::npos);
    CHECK(parseError(base + "[plant]\nmodel = \"mujoco\"\nrobot_radius_m = 0.3\n").find("robot_radius_m") !=
          std::string::npos);
    CHECK(parseError(base + "[plant]\nmjcf = \"no-such-robot.xml\"\n").find("plant.mjcf: no such file") !=
          std::string::npos);
    CHECK(parseError(base + "[imperfections]\nactuator_lag_s = 0.1\n").find("need [plant] model") != std::string::npos);
    CHECK(parseError(base + "[imperfections]\nodom_latency_s = [0.05, 0.01]\n").find("odom_latency_s") !=
          std::string::npos);
    CHECK(parseError(base + "[imperfections]\nodom_noise = 1\n").find("unknown key 'imperfections.odom_noise'") !=
          std::string::npos);
    CHECK(parseError(base + "[robust]\nestimator_gain = 0\n").find("robust.estimator_gain") != std::string::npos);
}

TEST_CASE("robust margin: from the trial's imperfections, zero for the paper's controllers and an ideal robot") {
    sim::Scenario s;
    std::string error;
    REQUIRE(sim::parseScenario(std::string(kBase) +
                                   "[plant]\nmodel = \"mujoco\"\n[imperfections]\n"
                                   "odom_position_sigma_m = 0.02\nodom_speed_sigma_mps = 0.03\nactuator_lag_s = 0.1\n",
                               "robot.toml", s, error));
    const sim::TrialImperfections drawn = sim::drawImperfections(s.imperfections, 1);
    CHECK(drawn.lagS == 0.1);
    const auto plus = sim::robustMarginOf(s, controller("circular-plus"), &drawn);
    // The led velocity set-point: the lag times twice the speed error (3 sigma, averaged by the
    // estimate's gain 0.5 to sigma / sqrt(3)), plus a_max tau^2 / 2 for the stop.
    CHECK(plus.lagAlong ==
          doctest::Approx(0.1 * 2.0 * 3.0 * 0.03 / std::sqrt(3.0) + 0.5 * s.controller.aMax * 0.01).epsilon(1e-5));
    CHECK(plus.estimate > 0.02f);  // 3.5 sigma, averaged by the estimate's gain
    CHECK(sim::robustMarginOf(s, controller("circular"), &drawn).total == 0.0f);
    const auto config = sim::loopConfig(s, s.obstacles, controller("circular-plus"), &drawn);
    CHECK(config.obstacles[0].radiusM == doctest::Approx(0.3f + plus.total));
    CHECK(config.estimator.enabled);
    // The planner's narrowest way counts the margin as room (4 cm beyond the bare robot's full
    // margins), down to 1 cm beyond the grown robot's.
    CHECK(plus.total > 0.03f);
    CHECK(config.route.fallbackClearanceM == doctest::Approx(0.01f));
    sim::Scenario noMargin = s;
    noMargin.robust.margin = false;
    const auto bare = sim::loopConfig(noMargin, noMargin.obstacles, controller("circular-plus"), &drawn);
    CHECK(bare.route.fallbackClearanceM == doctest::Approx(0.04f));
    // An external planner may drive up to its clamp, faster than v_des: the margin takes that.
    sim::Scenario external = s;
    external.nominal.external = true;
    external.nominal.vMaxMps = 2.0 * s.controller.vDesMps;
    CHECK(sim::robustMarginOf(external, controller("circular-plus"), &drawn).lagAcross > 1.5f * plus.lagAcross);
    s.robust.enabled = false;
    CHECK(sim::robustMarginOf(s, controller("circular-plus"), &drawn).total == 0.0f);
}
