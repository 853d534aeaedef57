// SPDX-License-Identifier: MIT
#pragma once
// earshot-node's configuration, read from TOML (docs/robot.md gives every key). Every key is
// checked: an unknown key, a wrong type or a bad value is one line naming the file, the line
// and the key.
#include <cstdint>
#include <string>

#include "earshot/app/loop_config.hpp"
#include "sim/scenario.hpp"

namespace hal::dds {

enum class Reliability : std::uint8_t { Reliable, BestEffort };
enum class Durability : std::uint8_t { Volatile, TransientLocal };

struct TopicQos {
    Reliability reliability = Reliability::Reliable;
    Durability durability = Durability::Volatile;
    int depth = 1;  ///< KEEP_LAST history depth
};

/// One topic: its ROS name (without the "rt/" prefix DDS sees) and QoS. An empty name: off.
struct TopicConfig {
    std::string name;
    TopicQos qos;
};

enum class AudioInput : std::uint8_t { None, Alsa };
enum class DetectorChoice : std::uint8_t { Robust, Paper };

struct NodeAudio {
    AudioInput source = AudioInput::None;
    std::string device = "default";
    int rateHz = 16000;
    int channels = 1;
    DetectorChoice detector = DetectorChoice::Robust;
    float fixedRisk = 0.0f;  ///< source "none": the constant risk z in [0, 1]
};

struct NodeConfig {
    std::string path;  ///< the file it was read from
    int domainId = 0;
    double rateHz = 50.0;
    std::string controller = "circular-plus";
    int realtimePriority = 0;  ///< SCHED_FIFO priority of the loop thread (0: normal scheduling)
    int cpu = -1;              ///< pin the loop thread to this CPU (-1: no pinning)
    TopicConfig cmdVelIn{"cmd_vel_in", {Reliability::BestEffort, Durability::Volatile, 1}};
    TopicConfig odom{"odom", {Reliability::BestEffort, Durability::Volatile, 1}};
    TopicConfig scan{"", {Reliability::BestEffort, Durability::Volatile, 1}};
    TopicConfig cmdVel{"cmd_vel", {Reliability::Reliable, Durability::Volatile, 1}};
    TopicConfig risk{"earshot/risk", {Reliability::Reliable, Durability::Volatile, 1}};
    TopicConfig diagnostics{"diagnostics", {Reliability::Reliable, Durability::Volatile, 10}};
    bool cmdVelInStamped = false;  ///< [types] cmd_vel_in = "TwistStamped" (else Twist)
    bool cmdVelStamped = false;    ///< [types] cmd_vel = "TwistStamped" (else Twist)
    double diagnosticsRateHz = 1.0;
    std::string odomFrame = "odom";       ///< Odometry header.frame_id expected ("" : any)
    std::string baseFrame = "base_link";  ///< Odometry child_frame_id expected ("" : any)
    double odomTimeoutS = 0.1;
    double cmdVelTimeoutS = 0.25;
    double scanTimeoutS = 0.5;
    double vMaxMps = 1.0;
    double vReverseMaxMps = 0.0;
    double speedTimeConstantS = 0.0;
    NodeAudio audio;
    sim::Scenario site;  ///< [node] site: obstacles, walls and gains (a scenario file)
};

/// Reads and validates the node's configuration (and the site scenario it names). On failure
/// returns false and sets `error` to one line "FILE:LINE: what is wrong".
[[nodiscard]] bool loadNodeConfig(const std::string& path, NodeConfig& out, std::string& error);
[[nodiscard]] bool parseNodeConfig(const std::string& text, const std::string& path, NodeConfig& out,
                                   std::string& error);

/// The control loop's configuration for the node: the site's obstacles and walls, the chosen
/// controller, the external nominal command with the configured limits and timeouts.
[[nodiscard]] earshot::app::LoopConfig nodeLoopConfig(const NodeConfig& config);

}  // namespace hal::dds
