// SPDX-License-Identifier: MIT
// Every scenario error is one line naming the file and, where there is one, the line.
#include <doctest/doctest.h>

#include <string>

#include "sil_support.hpp"
#include "sim/loop_config.hpp"

namespace {

std::string errorOf(const std::string& text) {
    sim::Scenario s;
    std::string error;
    const bool ok = sim::parseScenario(text, "/tmp/bad.toml", s, error);
    CHECK_FALSE(ok);
    CHECK(error.find('\n') == std::string::npos);
    return error;
}

const char* kMinimal = "[route]\nwaypoints = [[1.0, 2.0]]\n";

}  // namespace

TEST_CASE("a minimal scenario parses with the paper's defaults") {
    sim::Scenario s;
    std::string error;
    REQUIRE(sim::parseScenario(kMinimal, "/tmp/min.toml", s, error));
    CHECK(s.name == "min");
    CHECK(s.controller.c1 == 3.0);
    CHECK(s.controller.aspect == 1.8);
    CHECK(s.controller.qpWeightA == 1.0);
    CHECK(s.controller.qpWeightOmega == 1.0);
    CHECK(s.perturbationFactor == 2.0);
    CHECK(s.walls.size() == 4);
}

TEST_CASE("unknown key: file, line and the key") {
    const std::string e = errorOf(std::string(kMinimal) + "\n[controller]\nc1 = 3.0\ngain = 2\n");
    CHECK(e.rfind("/tmp/bad.toml:6: unknown key 'controller.gain'", 0) == 0);
    const std::string top = errorOf(std::string("colour = \"red\"\n") + kMinimal);
    CHECK(top.rfind("/tmp/bad.toml:1: unknown key 'colour'", 0) == 0);
    const std::string nested = errorOf(std::string(kMinimal) + "[[obstacles]]\ncenter = [1, 1]\nradius = 0.3\n");
    CHECK(nested.rfind("/tmp/bad.toml:5: unknown key 'obstacles.radius'", 0) == 0);
}

TEST_CASE("controller.qp_weight: a pair of weights, each in [0.001, 1000]") {
    sim::Scenario s;
    std::string error;
    REQUIRE(
        sim::parseScenario(std::string(kMinimal) + "[controller]\nqp_weight = [1, 0.3]\n", "/tmp/w.toml", s, error));
    CHECK(s.controller.qpWeightA == 1.0);
    CHECK(s.controller.qpWeightOmega == 0.3);
    CHECK(sim::filterParams(s, earshot::safety::BarrierMode::Elliptical).qpWeight.y() == 0.3f);
    CHECK(errorOf(std::string(kMinimal) + "[controller]\nqp_weight = [1, 0.3, 2]\n") ==
          "/tmp/bad.toml:4: 'controller.qp_weight' must be [w_a, w_omega]");
    CHECK(errorOf(std::string(kMinimal) + "[controller]\nqp_weight = [1, 0]\n") ==
          "/tmp/bad.toml:4: controller.qp_weight entries must be in [0.001, 1000]");
    CHECK(errorOf(std::string(kMinimal) + "[controller]\nqp_weight = [1, nan]\n").find("must be a finite number") !=
          std::string::npos);
    CHECK(errorOf(std::string(kMinimal) + "[controller]\nqp_weight = 0.3\n") ==
          "/tmp/bad.toml:4: 'controller.qp_weight' must be [w_a, w_omega]");
}

TEST_CASE("[nominal]: the external planner's settings, each checked") {
    sim::Scenario s;
    std::string error;
    REQUIRE(sim::parseScenario(
        std::string(kMinimal) + "[nominal]\nsource = \"external\"\nrate_hz = 20\noutages = [[1, 2], [3, 4.5]]\n",
        "/tmp/n.toml", s, error));
    CHECK(s.nominal.external);
    CHECK(s.nominal.rateHz == 20.0);
    REQUIRE(s.nominal.outagesS.size() == 2);
    CHECK(s.nominal.outagesS[1].second == 4.5);
    const auto config = sim::loopConfig(s, s.obstacles, sim::kControllers[3]);
    CHECK(config.nominal == earshot::app::NominalSource::External);
    CHECK_FALSE(config.planRoutes);
    CHECK_FALSE(config.resolveDeadlocks);
    CHECK(config.external.maxAgeUs == 250000u);
    CHECK(errorOf(std::string(kMinimal) + "[nominal]\nsource = \"planner\"\n") ==
          "/tmp/bad.toml:4: nominal.source must be \"tracker\" or \"external\", not \"planner\"");
    CHECK(errorOf(std::string(kMinimal) + "[nominal]\nrate = 10\n")
              .rfind("/tmp/bad.toml:4: unknown key 'nominal.rate'", 0) == 0);
    CHECK(errorOf(std::string(kMinimal) + "[nominal]\ncommand_timeout_s = 0\n") ==
          "/tmp/bad.toml:3: nominal.command_timeout_s must be in (0, 10]");
    CHECK(errorOf(std::string(kMinimal) + "[nominal]\noutages = [[2, 1]]\n").find("end > start") != std::string::npos);
}

TEST_CASE("wrong type: file, line, the key and the type found") {
    const std::string e = errorOf(std::string(kMinimal) + "[controller]\ndt_s = \"fast\"\n");
    CHECK(e == "/tmp/bad.toml:4: 'controller.dt_s' must be a number, not a string");
    const std::string p = errorOf("[route]\nwaypoints = [[1.0, 2.0, 3.0]]\n");
    CHECK(p.rfind("/tmp/bad.toml:2: 'route.waypoints[0]' must be a point [x, y]", 0) == 0);
    const std::string b = errorOf(std::string(kMinimal) + "[arena]\nboundary_walls = 1\n");
    CHECK(b == "/tmp/bad.toml:4: 'arena.boundary_walls' must be true or false, not an integer");
}

TEST_CASE("out-of-range values and TOML syntax errors name the line") {
    CHECK(errorOf(std::string(kMinimal) + "[[obstacles]]\ncenter = [1, 1]\nradius_m = -0.3\n")
              .rfind("/tmp/bad.toml:3: obstacles.radius_m must be > 0", 0) == 0);
    CHECK(errorOf("[route\nwaypoints = 1\n").rfind("/tmp/bad.toml:1: ", 0) == 0);
    CHECK(errorOf("[arena]\nwidth_m = 3\n").find("missing table [route]") != std::string::npos);
}

TEST_CASE("missing files: the scenario itself, and an audio file it names") {
    sim::Scenario s;
    std::string error;
    CHECK_FALSE(sim::loadScenario("/nonexistent/scenario.toml", s, error));
    CHECK(error == "/nonexistent/scenario.toml: cannot open scenario file");
    const std::string e = errorOf(std::string(kMinimal) + "[audio]\nfile = \"no-such.wav\"\n");
    CHECK(e == "/tmp/bad.toml:4: audio file '/tmp/no-such.wav' cannot be opened");
}
