// SPDX-License-Identifier: MIT
// earshot-node over DDS on the loopback interface, driven by this program through Cyclone's C
// API with the ROS 2 wire types: the filtered command equals the core's for the same inputs,
// stale and malformed inputs brake (counted) and the node recovers, a killed publisher process
// is survived, and the loop thread allocates nothing in its steady state. Nothing is left
// behind: every DDS entity is deleted, every child process reaped, /dev/shm unchanged.
#include <dds/dds.h>
#include <doctest/doctest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "earshot/app/control_loop.hpp"
#include "hal_dds/node.hpp"
#include "hal_dds/ros_convert.hpp"
#include "hal_dds/ros_types.hpp"
#include "loopback.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
namespace app = earshot::app;

double nowS() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

std::set<std::string> shmEntries() {
    std::set<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) names.insert(e.path().filename());
    return names;
}

std::string prefix() { return "earshot_test_" + std::to_string(getpid()) + "_"; }

hal::dds::NodeConfig nodeConfig(int domainId, const std::string& extra = "") {
    const std::string p = prefix();
    const std::string text =
        "[node]\nsite = \"site.toml\"\ncontroller = \"circular-plus\"\nrate_hz = 50\ndomain_id = " +
        std::to_string(domainId) + "\n[topics]\ncmd_vel_in = \"" + p + "cmd_vel_in\"\nodom = \"" + p +
        "odom\"\ncmd_vel = \"" + p + "cmd_vel\"\nscan = \"" + p + "scan\"\nrisk = \"" + p + "risk\"\ndiagnostics = \"" +
        p + "diagnostics\"\n" + extra;
    hal::dds::NodeConfig c;
    std::string error;
    const bool ok = hal::dds::parseNodeConfig(text, std::string(EARSHOT_DDS_TEST_DATA) + "/node.toml", c, error);
    INFO(error);
    REQUIRE(ok);
    return c;
}

/// This program's side of the wire: writers for odom, cmd_vel_in and scan, a reader of cmd_vel.
class Peer {
public:
    explicit Peer(dds_entity_t participant) {
        const std::string p = "rt/" + prefix();
        auto topic = [&](const dds_topic_descriptor_t* d, const std::string& name) {
            return dds_create_topic(participant, d, (p + name).c_str(), nullptr, nullptr);
        };
        dds_qos_t* qos = dds_create_qos();
        dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
        dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
        odom_ = dds_create_writer(participant, topic(&nav_msgs_msg_dds__Odometry__desc, "odom"), qos, nullptr);
        cmd_ = dds_create_writer(participant, topic(&geometry_msgs_msg_dds__Twist__desc, "cmd_vel_in"), qos, nullptr);
        scan_ = dds_create_writer(participant, topic(&sensor_msgs_msg_dds__LaserScan__desc, "scan"), qos, nullptr);
        dds_listener_t* l = dds_create_listener(this);
        dds_lset_data_available(l, &Peer::onCmdVel);
        out_ = dds_create_reader(participant, topic(&geometry_msgs_msg_dds__Twist__desc, "cmd_vel"), qos, l);
        dds_delete_listener(l);
        dds_delete_qos(qos);
        REQUIRE(odom_ > 0);
        REQUIRE(cmd_ > 0);
        REQUIRE(scan_ > 0);
        REQUIRE(out_ > 0);
    }

    void odom(double x, double y, double theta, double v, const char* frame = "odom") {
        nav_msgs_msg_dds__Odometry_ m{};
        std::string f = frame, child = "base_link";
        (void)hal::dds::fillHeader(0, f.data(), m.header);
        m.child_frame_id = child.data();
        m.pose.pose.position.x = x;
        m.pose.pose.position.y = y;
        m.pose.pose.orientation.z = std::sin(theta / 2);
        m.pose.pose.orientation.w = std::cos(theta / 2);
        m.twist.twist.linear.x = v;
        REQUIRE(dds_write(odom_, &m) == DDS_RETCODE_OK);
        lastOdomS = nowS();
    }
    void cmd(double v, double omega) {
        geometry_msgs_msg_dds__Twist_ t{};
        t.linear.x = v;
        t.angular.z = omega;
        REQUIRE(dds_write(cmd_, &t) == DDS_RETCODE_OK);
        lastCmdS = nowS();
    }
    void emptyScan() {
        sensor_msgs_msg_dds__LaserScan_ s{};
        std::string f = "laser";
        (void)hal::dds::fillHeader(0, f.data(), s.header);
        s.angle_increment = 0.01f;
        s.range_max = 10.0f;
        REQUIRE(dds_write(scan_, &s) == DDS_RETCODE_OK);
    }

    struct Out {
        double t, v, omega;
    };
    std::vector<Out> received() {
        const std::lock_guard<std::mutex> lock(mutex_);
        return log_;
    }
    Out last() {
        const std::lock_guard<std::mutex> lock(mutex_);
        return log_.empty() ? Out{0, NAN, NAN} : log_.back();
    }
    double lastOdomS = 0, lastCmdS = 0;

private:
    static void onCmdVel(dds_entity_t reader, void* arg) {
        auto& self = *static_cast<Peer*>(arg);
        geometry_msgs_msg_dds__Twist_ t{};
        void* samples[1] = {&t};
        dds_sample_info_t info{};
        while (dds_take(reader, samples, &info, 1, 1) > 0) {
            if (!info.valid_data) continue;
            const std::lock_guard<std::mutex> lock(self.mutex_);
            self.log_.push_back(Out{nowS(), t.linear.x, t.angular.z});
        }
    }
    dds_entity_t odom_ = 0, cmd_ = 0, scan_ = 0, out_ = 0;
    std::mutex mutex_;
    std::vector<Out> log_;
};

/// Publishes odom and cmd_vel_in every `periodMs` (50 Hz by default) for `seconds` (or until
/// `until` returns true).
template <class Until>
bool drive(Peer& peer, double seconds, double x, double v, double vCmd, Until until, int periodMs = 20) {
    const double end = nowS() + seconds;
    while (nowS() < end) {
        peer.odom(x, 0.0, 0.0, v);
        peer.cmd(vCmd, 0.0);
        if (until()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(periodMs));
    }
    return false;
}

bool waitFor(double seconds, const auto& condition) {
    const double end = nowS() + seconds;
    while (nowS() < end) {
        if (condition()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return condition();
}

/// The core's command for the same inputs: the same LoopConfig over ports that return them.
struct FixedOdom final : hal::OdometrySource {
    [[nodiscard]] hal::Status read(hal::OdomSample& out) override {
        out = sample;
        return hal::Status::Ok;
    }
    hal::OdomSample sample{};
};
struct FixedCommand final : hal::CommandSource {
    [[nodiscard]] hal::Status read(hal::VelocityCommand& out) override {
        out = command;
        return hal::Status::Ok;
    }
    hal::VelocityCommand command{};
};
struct LastCommand final : hal::ActuatorSink {
    [[nodiscard]] hal::Status write(const hal::ActuatorCommand& c) override {
        last = c;
        return hal::Status::Ok;
    }
    hal::ActuatorCommand last{};
};
struct ManualClock final : hal::Clock {
    [[nodiscard]] std::uint64_t nowUs() const override { return us; }
    std::uint64_t us = 1000000;
};

hal::ActuatorCommand coreCommand(const hal::dds::NodeConfig& config, float x, float v, float vCmd) {
    ManualClock clock;
    FixedOdom odom;
    FixedCommand command;
    LastCommand actuator;
    app::ControlLoop loop(hal::dds::nodeLoopConfig(config), clock, clock, odom, actuator, nullptr, &command);
    hal::ActuatorCommand previous{};
    for (int k = 0; k < 40; ++k) {
        odom.sample = hal::OdomSample{earshot::UnicycleState{x, 0.0f, v, 0.0f}, clock.us, true};
        command.command = hal::VelocityCommand{vCmd, 0.0f, clock.us, true};
        (void)loop.tick(app::RiskSample{});
        previous = actuator.last;
        clock.us += 20000;
    }
    return previous;
}

/// A child process, killed (SIGKILL) and reaped when the guard goes, whatever the test did.
class Child {
public:
    explicit Child(const std::vector<std::string>& argv) {
        std::vector<char*> args;
        for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        REQUIRE(posix_spawn(&pid_, args[0], nullptr, nullptr, args.data(), environ) == 0);
    }
    ~Child() { kill(); }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    void kill() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            int status = 0;
            (void)waitpid(pid_, &status, 0);
            pid_ = -1;
        }
    }

private:
    pid_t pid_ = -1;
};

struct Fixture {
    Fixture() : shmBefore(shmEntries()) {
        dds_test::setLoopbackEnvironment();  // for child processes
        REQUIRE(domain.ok());
    }
    ~Fixture() { CHECK(shmEntries() == shmBefore); }
    std::set<std::string> shmBefore;
    dds_test::LoopbackDomain domain;
};

}  // namespace

TEST_CASE("earshot-node: the filtered command is the core's for the same inputs") {
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    Peer peer(f.domain.participant());
    // 1.2 m short of an obstacle at 0.5 m/s, the planner asks for 1 m/s straight at it. Odometry
    // comes every 4 ms, so every tick has a new sample (a held one is carried forward).
    REQUIRE(drive(
        peer, 3.0, 0.3, 0.5, 1.0, [&] { return node.status().counters.ticks > 60; }, 4));
    (void)drive(
        peer, 0.5, 0.3, 0.5, 1.0, [] { return false; }, 4);
    const hal::ActuatorCommand core = coreCommand(config, 0.3f, 0.5f, 1.0f);
    const Peer::Out got = peer.last();
    CHECK(got.v == static_cast<double>(core.velocityMps));
    CHECK(got.omega == static_cast<double>(core.omegaRadps));
    CHECK(core.velocityMps < 0.5f + 2.5f * 0.02f - 1e-3f);  // the barrier did bind: not the box limit
    const hal::dds::NodeStatus s = node.status();
    CHECK(s.lastOutcome == app::TickOutcome::Filtered);
    CHECK(s.counters.cmdRejected == 0u);
    CHECK(s.counters.odomRejected == 0u);
    node.stop();
}

TEST_CASE("earshot-node: stale odom or cmd_vel_in brakes within one period of the timeout, then recovers") {
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    Peer peer(f.domain.participant());
    // Free space behind the robot (x = -5): filtered = v + min(0.8 - v, a_max dt) = 0.55. Without
    // usable odometry the command is a stop (v = 0); without a planner command the filter guards
    // a braking nominal: v + a dt = 0.5 - a_max dt = 0.45.
    const double filtered = 0.55, stop = 0.0, braking = 0.45;
    auto near = [](double a, double b) { return std::fabs(a - b) < 1e-5; };
    REQUIRE(drive(peer, 3.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, filtered); }));
    const double period = 1.0 / config.rateHz, slack = 0.02;  // slack: scheduling and loopback transport

    SUBCASE("odom stops") {
        const std::uint32_t staleBefore = node.status().faults.odometry.stale;
        double lastOdom = peer.lastOdomS;
        const double until = nowS() + 1.0;
        while (nowS() < until && !near(peer.last().v, stop)) {
            peer.cmd(0.8, 0.0);  // the planner keeps going
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        const std::vector<Peer::Out> log = peer.received();
        double firstBrake = -1;
        for (const auto& o : log) {
            if (o.t > lastOdom && near(o.v, stop) && firstBrake < 0) firstBrake = o.t;
        }
        REQUIRE(firstBrake > 0);
        CHECK(firstBrake - lastOdom <= config.odomTimeoutS + period + slack);
        CHECK(firstBrake - lastOdom >= config.odomTimeoutS - period);
        CHECK(node.status().faults.odometry.stale > staleBefore);
        // Data returns: filtered again.
        CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, filtered); }));
        lastOdom = 0;
    }
    SUBCASE("cmd_vel_in stops") {
        const std::uint32_t staleBefore = node.status().faults.command.stale;
        const double lastCmd = peer.lastCmdS;
        const double until = nowS() + 1.0;
        while (nowS() < until && !near(peer.last().v, braking)) {
            peer.odom(-5.0, 0.0, 0.0, 0.5);  // odometry keeps coming
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        double firstBrake = -1;
        for (const auto& o : peer.received()) {
            if (o.t > lastCmd && near(o.v, braking) && firstBrake < 0) firstBrake = o.t;
        }
        REQUIRE(firstBrake > 0);
        CHECK(firstBrake - lastCmd <= config.cmdVelTimeoutS + period + slack);
        CHECK(firstBrake - lastCmd >= config.cmdVelTimeoutS - period);
        CHECK(node.status().faults.command.stale > staleBefore);
        CHECK(node.status().lastOutcome == app::TickOutcome::CommandLost);
        CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, filtered); }));
    }
    node.stop();
}

TEST_CASE("earshot-node: malformed and out-of-range messages are counted, braked on, and survived") {
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    Peer peer(f.domain.participant());
    auto near = [](double a, double b) { return std::fabs(a - b) < 1e-5; };
    REQUIRE(drive(peer, 3.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));

    auto brakesWith = [&](auto&& publishBad) {
        const double end = nowS() + 1.0;
        while (nowS() < end) {
            publishBad();
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            if (near(peer.last().v, 0.45) || near(peer.last().v, 0.0)) return true;  // guarded brake, or stop
        }
        return false;
    };
    const auto before = node.status();
    CHECK(brakesWith([&] {
        peer.odom(NAN, 0.0, 0.0, 0.5);
        peer.cmd(0.8, 0.0);
    }));
    CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));
    CHECK(brakesWith([&] {
        peer.odom(-5.0, 1e9, 0.0, 0.5);
        peer.cmd(0.8, 0.0);
    }));
    CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));
    CHECK(brakesWith([&] {
        peer.odom(-5.0, 0.0, 0.0, 0.5, "map");  // a pose in another frame
        peer.cmd(0.8, 0.0);
    }));
    CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));
    CHECK(brakesWith([&] {
        peer.odom(-5.0, 0.0, 0.0, 0.5);
        peer.cmd(NAN, 0.0);
    }));
    CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));
    CHECK(brakesWith([&] {
        peer.odom(-5.0, 0.0, 0.0, 0.5);
        peer.cmd(1e6, 0.0);
    }));
    CHECK(drive(peer, 2.0, -5.0, 0.5, 0.8, [&] { return near(peer.last().v, 0.55); }));
    for (int i = 0; i < 5; ++i) peer.emptyScan();
    CHECK(waitFor(1.0, [&] { return node.status().counters.scansMalformed >= 5; }));
    const auto after = node.status();
    CHECK(after.counters.odomRejected >= before.counters.odomRejected + 3);
    CHECK(after.counters.cmdRejected >= before.counters.cmdRejected + 2);
    CHECK(after.faults.odometry.invalid > before.faults.odometry.invalid);
    CHECK(after.faults.command.invalid > before.faults.command.invalid);
    CHECK(after.scanStale);  // no well-formed scan arrived
    CHECK(node.running());
    node.stop();
}

TEST_CASE("earshot-node: a killed publisher process brakes the robot, counted, and it recovers") {
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    const std::vector<std::string> argv{
        EARSHOT_FAKE_ROBOT, "--domain", std::to_string(f.domain.domainId()), "--topic-prefix", prefix(), "--x", "-8",
        "--speed",          "0.4"};
    {
        Child robot(argv);
        REQUIRE(waitFor(10.0, [&] {
            const auto s = node.status();
            return s.lastOutcome == app::TickOutcome::Filtered && s.lastCommand.velocityMps > 0.3f;
        }));
        const std::uint32_t staleBefore = node.status().faults.odometry.stale;
        robot.kill();
        CHECK(waitFor(1.0, [&] { return node.status().lastCommand.velocityMps == 0.0f; }));  // a stop
        const auto s = node.status();
        CHECK(s.lastOutcome == app::TickOutcome::Braked);
        CHECK(s.faults.odometry.stale > staleBefore);
    }
    {
        Child robot(argv);  // the publisher comes back
        CHECK(waitFor(10.0, [&] {
            const auto s = node.status();
            return s.lastOutcome == app::TickOutcome::Filtered && s.lastCommand.velocityMps > 0.3f;
        }));
    }
    node.stop();
}

TEST_CASE("earshot-node: TwistStamped in and out, as ros2_control's diff_drive_controller takes it") {
    Fixture f;
    const hal::dds::NodeConfig config =
        nodeConfig(f.domain.domainId(), "[types]\ncmd_vel_in = \"TwistStamped\"\ncmd_vel = \"TwistStamped\"\n");
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    const std::string p = "rt/" + prefix();
    const dds_entity_t pp = f.domain.participant();
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    const dds_entity_t odomTopic =
        dds_create_topic(pp, &nav_msgs_msg_dds__Odometry__desc, (p + "odom").c_str(), nullptr, nullptr);
    const dds_entity_t inTopic =
        dds_create_topic(pp, &geometry_msgs_msg_dds__TwistStamped__desc, (p + "cmd_vel_in").c_str(), nullptr, nullptr);
    const dds_entity_t outTopic =
        dds_create_topic(pp, &geometry_msgs_msg_dds__TwistStamped__desc, (p + "cmd_vel").c_str(), nullptr, nullptr);
    const dds_entity_t odomWriter = dds_create_writer(pp, odomTopic, qos, nullptr);
    const dds_entity_t inWriter = dds_create_writer(pp, inTopic, qos, nullptr);
    const dds_entity_t outReader = dds_create_reader(pp, outTopic, qos, nullptr);
    dds_delete_qos(qos);
    REQUIRE(odomWriter > 0);
    REQUIRE(inWriter > 0);
    REQUIRE(outReader > 0);
    std::string odomFrame = "odom", base = "base_link";
    bool got = false;
    double v = 0;
    std::string frame;
    const double end = nowS() + 5.0;
    while (nowS() < end && !(got && std::fabs(v - 0.55) < 1e-5)) {
        nav_msgs_msg_dds__Odometry_ m{};
        (void)hal::dds::fillHeader(0, odomFrame.data(), m.header);
        m.child_frame_id = base.data();
        m.pose.pose.position.x = -5.0;
        m.pose.pose.orientation.w = 1.0;
        m.twist.twist.linear.x = 0.5;
        REQUIRE(dds_write(odomWriter, &m) == DDS_RETCODE_OK);
        geometry_msgs_msg_dds__TwistStamped_ in{};
        std::string inFrame = "base_link";
        (void)hal::dds::fillHeader(0, inFrame.data(), in.header);
        in.twist.linear.x = 0.8;
        REQUIRE(dds_write(inWriter, &in) == DDS_RETCODE_OK);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        geometry_msgs_msg_dds__TwistStamped_ out{};
        void* samples[1] = {&out};
        dds_sample_info_t info{};
        while (dds_take(outReader, samples, &info, 1, 1) > 0) {
            if (!info.valid_data) continue;
            got = true;
            v = out.twist.linear.x;
            frame = out.header.frame_id != nullptr ? out.header.frame_id : "";
        }
        dds_sample_free(&out, &geometry_msgs_msg_dds__TwistStamped__desc, DDS_FREE_CONTENTS);
    }
    node.stop();
    REQUIRE(got);
    CHECK(v == doctest::Approx(0.55).epsilon(1e-5));  // the filtered command, as with Twist
    CHECK(frame == "base_link");
}

TEST_CASE("earshot-node: stops cleanly while inputs keep arriving, leaving the drive a stop") {
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    Peer peer(f.domain.participant());
    std::atomic<bool> publishing{true};
    std::thread publisher([&] {
        while (publishing) {
            peer.odom(-5.0, 0.0, 0.0, 0.5);
            peer.cmd(0.8, 0.0);
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        }
    });
    for (int run = 0; run < 8; ++run) {
        hal::dds::Node node(config);
        std::string error;
        REQUIRE_MESSAGE(node.start(error), error);
        std::this_thread::sleep_for(std::chrono::milliseconds(150 + 20 * run));
        node.stop();  // listeners are firing all the while
        const hal::dds::NodeStatus s = node.status();
        CHECK(s.counters.odomReceived > 0u);  // the counters outlive the DDS entities
        CHECK(s.counters.cmdReceived > 0u);
        CHECK(s.counters.commandsPublished > 0u);
    }
    publishing = false;
    publisher.join();
    // The last thing the drive heard from the node was a stop.
    CHECK(waitFor(1.0, [&] { return peer.last().v == 0.0 && peer.last().omega == 0.0; }));
}

namespace {
struct AllocProbe {
    std::uint64_t armAt = 100, readAt = 200;
    alloc_count::Counts counts{};
    bool done = false;
};
void allocHook(void* arg, std::uint64_t tick) {
    auto& p = *static_cast<AllocProbe*>(arg);
    if (tick == p.armAt) alloc_count::armThisThread();
    if (tick == p.readAt) {
        p.counts = alloc_count::disarmThisThread();
        p.done = true;
    }
}
}  // namespace

TEST_CASE("earshot-node: the loop thread allocates nothing in its steady state") {
    if (!alloc_count::mallocCountingActive()) return;  // AddressSanitizer owns malloc
    Fixture f;
    const hal::dds::NodeConfig config = nodeConfig(f.domain.domainId());
    hal::dds::Node node(config);
    AllocProbe probe;
    node.setLoopThreadHook(&allocHook, &probe);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    Peer peer(f.domain.participant());
    // Inputs flowing, going stale and returning: every branch of a tick runs while armed.
    (void)drive(peer, 2.5, 0.3, 0.5, 1.0, [&] { return node.status().counters.ticks > 150; });
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    (void)drive(peer, 3.0, 0.3, 0.5, 1.0, [&] { return node.status().counters.ticks > 230; });
    node.stop();
    REQUIRE(probe.done);
    CHECK(probe.counts.total() == 0u);
}

#if EARSHOT_HAVE_ALSA
TEST_CASE("earshot-node: a live ALSA microphone feeds the loop's risk without stalls or overruns") {
    // No sound card here: a test ALSA device that captures in real time (alsa_clock_pcm.cpp),
    // declared in a configuration of our own that alsa-lib reads instead of the system's.
    std::string pattern = (std::filesystem::temp_directory_path() / "earshot_node_alsa_XXXXXX").string();
    REQUIRE(::mkdtemp(pattern.data()) != nullptr);
    struct Cleanup {
        std::string dir;
        ~Cleanup() {
            ::unsetenv("ALSA_CONFIG_PATH");
            std::error_code ignored;
            std::filesystem::remove_all(dir, ignored);
        }
    } cleanup{pattern};
    const std::string conf = pattern + "/asound.conf";
    {
        std::ofstream out(conf);
        out << "pcm_type.earshot_clock { lib \"" << EARSHOT_ALSA_CLOCK_PLUGIN << "\" }\n"
            << "pcm.earshot_clock { type earshot_clock }\n";
    }
    REQUIRE(::setenv("ALSA_CONFIG_PATH", conf.c_str(), 1) == 0);

    Fixture f;
    const hal::dds::NodeConfig config =
        nodeConfig(f.domain.domainId(), "[audio]\nsource = \"alsa\"\ndevice = \"earshot_clock\"\nrate_hz = 16000\n");
    hal::dds::Node node(config);
    std::string error;
    REQUIRE_MESSAGE(node.start(error), error);
    Peer peer(f.domain.participant());
    (void)drive(peer, 0.6, -5.0, 0.5, 0.8, [] { return false; });
    const hal::dds::NodeStatus early = node.status();
    (void)drive(peer, 1.5, -5.0, 0.5, 0.8, [] { return false; });
    const hal::dds::NodeStatus late = node.status();
    node.stop();
    CHECK(late.counters.ticks > early.counters.ticks + 60);
    CHECK(late.faults.risk.audioFault == early.faults.risk.audioFault);  // samples kept flowing
    CHECK(late.audioOverruns == 0u);
    CHECK(late.audioMissingSamples == 0u);
    CHECK(late.lastOutcome == app::TickOutcome::Filtered);
}
#endif
