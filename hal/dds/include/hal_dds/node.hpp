// SPDX-License-Identifier: MIT
#pragma once
// earshot-node's runtime: the firmware ControlLoop between a planner and the drive, its ports
// over Cyclone DDS with ROS 2 wire types (docs/robot.md).
//   DDS threads (listeners): cmd_vel_in, odom, scan -> Latest<> slots (a copy under a mutex)
//   loop thread: absolute-deadline sleep on CLOCK_MONOTONIC, audio risk, ControlLoop::tick,
//                the command into a mailbox; it never waits on a lock and never allocates
//   publisher thread: cmd_vel, risk and diagnostics out (dds_write allocates: not on the loop)
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "earshot/app/control_loop.hpp"
#include "hal_dds/latest.hpp"
#include "hal_dds/node_config.hpp"
#include "hal_dds/ros_types.hpp"
#include "hal_host/clocks.hpp"

namespace hal::dds {

/// Counters of what came in and went out (saturating is not needed at 64 bits).
struct NodeCounters {
    std::uint64_t ticks = 0;
    std::uint64_t odomReceived = 0;
    std::uint64_t odomRejected = 0;  ///< invalid values or a frame id other than configured
    std::uint64_t cmdReceived = 0;
    std::uint64_t cmdRejected = 0;           ///< non-finite or out-of-range values
    std::uint64_t cmdIgnoredComponents = 0;  ///< commands with linear.y/z or angular.x/y set
    std::uint64_t scansReceived = 0;
    std::uint64_t scansMalformed = 0;
    std::uint64_t commandsPublished = 0;
    std::uint64_t publishSkipped = 0;  ///< ticks whose command was not published: the publisher held the outbox
    std::uint64_t writeErrors = 0;
};

/// Loop timing: the period's deviation from nominal (jitter), wake-up lateness and the tick's
/// execution time [us], from fixed 10 us histograms.
struct NodeTiming {
    std::uint64_t periods = 0;
    double periodMeanUs = 0.0;
    std::uint32_t jitterP50Us = 0, jitterP99Us = 0, jitterMaxUs = 0;
    std::uint32_t latenessP99Us = 0, latenessMaxUs = 0;
    std::uint32_t execP50Us = 0, execP99Us = 0, execMaxUs = 0;
    std::uint64_t overruns = 0;  ///< ticks that started a full period late (deadline re-anchored)
};

struct NodeStatus {
    NodeCounters counters;
    earshot::app::LoopFaults faults{};
    hal::ActuatorCommand lastCommand{};
    earshot::app::TickOutcome lastOutcome = earshot::app::TickOutcome::Braked;
    float risk = 0.0f;
    bool scanStale = true;  ///< a scan topic is configured and no well-formed scan is recent
    std::uint64_t audioOverruns = 0;
    std::uint64_t audioMissingSamples = 0;
    NodeTiming timing;
};

class Node {
public:
    explicit Node(NodeConfig config);
    ~Node();
    Node(const Node&) = delete;
    Node& operator=(const Node&) = delete;

    /// Opens the audio device, creates the DDS entities and starts the threads. False with a
    /// one-line error naming the config file and the key that failed (then nothing runs).
    [[nodiscard]] bool start(std::string& error);
    /// Stops the threads and deletes every DDS entity. Idempotent.
    void stop();
    [[nodiscard]] bool running() const { return running_.load(); }
    /// The loop thread runs at SCHED_FIFO node.realtime_priority.
    [[nodiscard]] bool realtime() const { return realtime_; }
    /// What start() could not do but ran without (one line; empty if nothing), e.g. SCHED_FIFO
    /// not permitted to this process.
    [[nodiscard]] const std::string& warning() const { return warning_; }

    /// A consistent copy of the counters, faults and timing (taken under a lock).
    [[nodiscard]] NodeStatus status() const;
    [[nodiscard]] const NodeConfig& config() const { return config_; }

    /// For tests: called on the loop thread after every tick with the tick count (e.g. to arm
    /// and read a per-thread allocation counter in the steady state). Set before start().
    void setLoopThreadHook(void (*hook)(void*, std::uint64_t), void* arg);

private:
    struct Dds;
    struct Audio;
    class OdomPort;
    class CommandPort;
    class ActuatorPort;
    struct Outbox {
        hal::ActuatorCommand command{};
        float risk = 0.0f;
        std::uint64_t tick = 0;
    };

    static void onOdom(std::int32_t reader, void* arg);
    static void onCommand(std::int32_t reader, void* arg);
    static void onScan(std::int32_t reader, void* arg);
    [[nodiscard]] bool createEntities(std::string& error);
    [[nodiscard]] bool openAudio(std::string& error);
    void releaseEntities();
    /// cmd_vel as configured (Twist, or TwistStamped stamped now in the base frame).
    std::int32_t writeTwist(const geometry_msgs_msg_dds__Twist_& twist);
    void loopThread();
    void publisherThread();
    void noteTiming(std::uint64_t startUs, std::uint64_t deadlineUs, std::uint64_t endUs);
    NodeTiming timingSummary() const;

    NodeConfig config_;
    earshot::app::LoopConfig loopConfig_;
    std::uint32_t periodUs_;
    float vMax_;
    float vReverseMax_;
    std::unique_ptr<Dds> dds_;
    std::unique_ptr<Audio> audio_;
    std::unique_ptr<OdomPort> odomPort_;
    std::unique_ptr<CommandPort> commandPort_;
    std::unique_ptr<ActuatorPort> actuatorPort_;
    std::unique_ptr<hal::host::WallClock> clock_;
    std::unique_ptr<earshot::app::ControlLoop> loop_;

    std::atomic<bool> running_{false};
    bool realtime_ = false;
    std::string warning_;
    std::thread loopThread_;
    std::thread publisherThread_;

    // Loop -> publisher: the newest command, taken by the publisher (try-lock on the loop side).
    std::mutex outboxMutex_;
    std::condition_variable outboxReady_;
    Outbox outbox_{};
    bool outboxFresh_ = false;
    std::atomic<std::uint64_t> publishSkipped_{0};

    // Loop -> status readers: refreshed every tick when the lock is free.
    mutable std::mutex statusMutex_;
    NodeStatus status_{};

    // Timing histograms (10 us bins, the last one open-ended), sized at construction.
    std::vector<std::uint32_t> jitterHist_, latenessHist_, execHist_;
    std::uint32_t jitterMax_ = 0, latenessMax_ = 0, execMax_ = 0;
    std::uint64_t periods_ = 0, overruns_ = 0;
    double periodSumUs_ = 0.0;
    std::uint64_t lastStartUs_ = 0;

    void (*hook_)(void*, std::uint64_t) = nullptr;
    void* hookArg_ = nullptr;
};

}  // namespace hal::dds
