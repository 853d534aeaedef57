// SPDX-License-Identifier: MIT
// earshot-node's configuration: every key read, every bad value one line naming the file, the
// line and the key, and the loop configuration the node runs.
#include <doctest/doctest.h>

#include <string>

#include "hal_dds/node_config.hpp"

namespace {

const std::string kPath = std::string(EARSHOT_DDS_TEST_DATA) + "/node.toml";
const std::string kMinimal = "[node]\nsite = \"site.toml\"\n";

std::string errorOf(const std::string& text) {
    hal::dds::NodeConfig c;
    std::string error;
    CHECK_FALSE(hal::dds::parseNodeConfig(text, kPath, c, error));
    return error;
}

}  // namespace

TEST_CASE("node config: defaults, the site's obstacles and the loop it runs") {
    hal::dds::NodeConfig c;
    std::string error;
    REQUIRE_MESSAGE(hal::dds::parseNodeConfig(kMinimal, kPath, c, error), error);
    CHECK(c.rateHz == 50.0);
    CHECK(c.controller == "circular-plus");
    CHECK(c.cmdVelIn.name == "cmd_vel_in");
    CHECK(c.odom.qos.reliability == hal::dds::Reliability::BestEffort);
    CHECK(c.cmdVel.qos.reliability == hal::dds::Reliability::Reliable);
    CHECK(c.scan.name.empty());
    REQUIRE(c.site.obstacles.size() == 1);
    const earshot::app::LoopConfig loop = hal::dds::nodeLoopConfig(c);
    CHECK(loop.nominal == earshot::app::NominalSource::External);
    CHECK(loop.period.us() == 20000u);
    CHECK(loop.odometry.maxAgeUs == 100000u);
    CHECK(loop.external.maxAgeUs == 250000u);
    CHECK(loop.filter.relax);  // a -plus controller
    CHECK_FALSE(loop.planRoutes);
    CHECK(loop.obstacles.size() == 1);
}

TEST_CASE("node config: topics, QoS, frames, inputs and audio are read") {
    hal::dds::NodeConfig c;
    std::string error;
    const std::string text =
        kMinimal +
        "rate_hz = 100\ncontroller = \"elliptical\"\n[topics]\nodom = \"robot/odom\"\n"
        "scan = \"scan\"\n[qos.cmd_vel]\nreliability = \"best_effort\"\ndepth = 5\n"
        "durability = \"transient_local\"\n[frames]\nodom = \"\"\n[inputs]\n"
        "cmd_vel_timeout_s = 0.5\nv_reverse_max_mps = 0.2\n[audio]\nsource = \"none\"\nrisk = 1.0\n";
    REQUIRE_MESSAGE(hal::dds::parseNodeConfig(text, kPath, c, error), error);
    CHECK(c.rateHz == 100.0);
    CHECK(c.controller == "elliptical");
    CHECK(c.odom.name == "robot/odom");
    CHECK(c.scan.name == "scan");
    CHECK(c.cmdVel.qos.reliability == hal::dds::Reliability::BestEffort);
    CHECK(c.cmdVel.qos.depth == 5);
    CHECK(c.cmdVel.qos.durability == hal::dds::Durability::TransientLocal);
    CHECK(c.odomFrame.empty());
    CHECK(c.audio.fixedRisk == 1.0f);
    const earshot::app::LoopConfig loop = hal::dds::nodeLoopConfig(c);
    CHECK(loop.external.maxAgeUs == 500000u);
    CHECK(loop.external.vReverseMaxMps == doctest::Approx(0.2));
    CHECK(loop.period.us() == 10000u);
}

TEST_CASE("node config: a bad file is one line naming the file, the line and the key") {
    CHECK(errorOf(kMinimal + "[topics]\nodm = \"odom\"\n").rfind(kPath + ":4: unknown key 'topics.odm'", 0) == 0);
    CHECK(errorOf(kMinimal + "[qos.odom]\nreliability = \"relable\"\n") ==
          kPath + ":4: qos.odom.reliability must be \"reliable\" or \"best_effort\", not \"relable\"");
    CHECK(errorOf(kMinimal + "[qos.odom]\ndepth = 0\n") == kPath + ":4: qos.odom.depth must be in [1, 1000]");
    CHECK(errorOf(kMinimal + "controller = \"nominal\"\n").find("node.controller must be") != std::string::npos);
    CHECK(errorOf(kMinimal + "rate_hz = 0\n") == kPath + ":3: node.rate_hz must be in [1, 1000]");
    CHECK(errorOf(kMinimal + "[inputs]\ncmd_vel_timeout_s = 0.001\n") ==
          kPath + ":4: inputs.cmd_vel_timeout_s must be in [1 / node.rate_hz, 10] s");
    CHECK(errorOf(kMinimal + "[qos.odom]\ndurability = \"transient_local\"\n") ==
          kPath + ":4: qos.odom.durability must be \"volatile\" for an input");
    CHECK(errorOf("[node]\n") == kPath + ":1: missing key 'node.site' (a scenario file with the site's obstacles)");
    CHECK(errorOf("[node]\nsite = \"nope.toml\"\n").find("node.site: ") != std::string::npos);
    CHECK(errorOf(kMinimal + "[topics]\ncmd_vel = \"cmd vel\"\n").find("is not a ROS topic name") != std::string::npos);
    CHECK(errorOf(kMinimal + "[topics]\nodom = \"\"\n").find("topics.odom must not be empty") != std::string::npos);
    CHECK(errorOf(kMinimal + "[audio]\nsource = \"pulse\"\n").find("audio.source must be") != std::string::npos);
    CHECK(errorOf(kMinimal + "[inputs]\nodom_timeout_s = 0.001\n") ==
          kPath + ":4: inputs.odom_timeout_s must be in [1 / node.rate_hz, 10] s");
    CHECK(errorOf(kMinimal + "rate_hz = 5\n") ==
          kPath + ":3: inputs.odom_timeout_s must be in [1 / node.rate_hz, 10] s");
    CHECK(errorOf(kMinimal + "[audio]\nrate_hz = 100\n") == kPath + ":4: audio.rate_hz must be in [8000, 48000]");
    CHECK(errorOf(kMinimal + "[types]\ncmd_vel = \"Twist2\"\n") ==
          kPath + ":4: types.cmd_vel must be \"Twist\" or \"TwistStamped\", not \"Twist2\"");
    CHECK(errorOf(kMinimal + "[extra]\n").rfind(kPath + ":3: unknown key 'extra'", 0) == 0);
    hal::dds::NodeConfig c;
    std::string error;
    CHECK_FALSE(hal::dds::loadNodeConfig("/nonexistent/node.toml", c, error));
    CHECK(error == "/nonexistent/node.toml: cannot open the node's config file");
}
