// SPDX-License-Identifier: MIT
// earshot_fake_robot: a robot and a planner on the other side of earshot-node, written against
// Cyclone DDS's C API with the ROS 2 wire types. The planner publishes a Twist on cmd_vel_in
// straight along the robot's heading; the robot integrates the unicycle under the cmd_vel it
// receives (held between messages) and publishes its Odometry. Both at --rate Hz, for
// --duration s or until killed. With --csv it logs every cmd_vel it receives (monotonic time,
// v, omega) and, at the end, its closest approach to the site's obstacles.
#include <dds/dds.h>
#include <CLI/CLI.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>
#include <vector>

#include "hal_dds/ros_convert.hpp"
#include "hal_dds/ros_types.hpp"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

double monotonicS() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Received {
    std::mutex mutex;
    double v = 0.0, omega = 0.0;
    bool any = false;
    std::vector<std::array<double, 3>> log;
};

void onCmdVel(dds_entity_t reader, void* arg) {
    auto& r = *static_cast<Received*>(arg);
    geometry_msgs_msg_dds__Twist_ twist{};
    void* samples[1] = {&twist};
    dds_sample_info_t info{};
    while (dds_take(reader, samples, &info, 1, 1) > 0) {
        if (!info.valid_data) continue;
        const std::lock_guard<std::mutex> lock(r.mutex);
        r.v = twist.linear.x;
        r.omega = twist.angular.z;
        r.any = true;
        r.log.push_back({monotonicS(), twist.linear.x, twist.angular.z});
    }
}

dds_qos_t* qos(bool reliable) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    return q;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot_fake_robot: a scripted planner and a unicycle robot over DDS"};
    int domain = 0;
    double rateHz = 50.0, durationS = 0.0, speed = 0.5, x = 0.0, y = 0.0, theta = 0.0;
    std::string prefix, csvPath;
    std::vector<double> obstacles;  // x, y, r triples
    app.add_option("--domain", domain, "DDS domain id");
    app.add_option("--rate", rateHz, "publishing rate [Hz]");
    app.add_option("--duration", durationS, "seconds to run (0: until SIGINT/SIGTERM/SIGKILL)");
    app.add_option("--speed", speed, "the planner's forward speed [m/s]");
    app.add_option("--x", x, "start x [m]");
    app.add_option("--y", y, "start y [m]");
    app.add_option("--theta", theta, "start heading [rad]");
    app.add_option("--topic-prefix", prefix, "prepended to cmd_vel_in, odom and cmd_vel");
    app.add_option("--obstacle", obstacles, "x y r of an obstacle, for the closest-approach report")->expected(3, -1);
    app.add_option("--csv", csvPath, "log every received cmd_vel here");
    CLI11_PARSE(app, argc, argv);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    const dds_entity_t participant = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant < 0) {
        std::fprintf(stderr, "earshot_fake_robot: cannot join domain %d (%s)\n", domain, dds_strretcode(participant));
        return 1;
    }
    const std::string in = "rt/" + prefix + "cmd_vel_in";
    const std::string od = "rt/" + prefix + "odom";
    const std::string out = "rt/" + prefix + "cmd_vel";
    const dds_entity_t tIn =
        dds_create_topic(participant, &geometry_msgs_msg_dds__Twist__desc, in.c_str(), nullptr, nullptr);
    const dds_entity_t tOdom =
        dds_create_topic(participant, &nav_msgs_msg_dds__Odometry__desc, od.c_str(), nullptr, nullptr);
    const dds_entity_t tOut =
        dds_create_topic(participant, &geometry_msgs_msg_dds__Twist__desc, out.c_str(), nullptr, nullptr);
    dds_qos_t* reliable = qos(true);
    const dds_entity_t wIn = dds_create_writer(participant, tIn, reliable, nullptr);
    const dds_entity_t wOdom = dds_create_writer(participant, tOdom, reliable, nullptr);
    Received received;
    dds_listener_t* listener = dds_create_listener(&received);
    dds_lset_data_available(listener, onCmdVel);
    dds_qos_t* bestEffort = qos(false);
    const dds_entity_t rOut = dds_create_reader(participant, tOut, bestEffort, listener);
    dds_delete_listener(listener);
    dds_delete_qos(reliable);
    dds_delete_qos(bestEffort);
    if (tIn < 0 || tOdom < 0 || tOut < 0 || wIn < 0 || wOdom < 0 || rOut < 0) {
        std::fprintf(stderr, "earshot_fake_robot: cannot create the DDS entities\n");
        dds_delete(participant);
        return 1;
    }

    double v = 0.0;
    double closest = INFINITY;
    const double dt = 1.0 / rateHz;
    const double t0 = monotonicS();
    double next = t0;
    char odomFrame[] = "odom";
    char baseFrame[] = "base_link";
    while (!g_stop.load() && (durationS <= 0.0 || monotonicS() - t0 < durationS)) {
        next += dt;
        const timespec wake{static_cast<time_t>(next), static_cast<long>((next - std::floor(next)) * 1e9)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
        double vCmd = 0.0, omega = 0.0;
        {
            const std::lock_guard<std::mutex> lock(received.mutex);
            if (received.any) {
                vCmd = received.v;
                omega = received.omega;
            }
        }
        // The drive follows the filtered speed command; the pose integrates over the period.
        v = vCmd;
        theta += omega * dt;
        x += v * std::cos(theta) * dt;
        y += v * std::sin(theta) * dt;
        for (std::size_t i = 0; i + 2 < obstacles.size(); i += 3) {
            closest = std::min(closest, std::hypot(x - obstacles[i], y - obstacles[i + 1]) - obstacles[i + 2]);
        }
        nav_msgs_msg_dds__Odometry_ odom{};
        (void)hal::dds::fillHeader(0, odomFrame, odom.header);
        odom.child_frame_id = baseFrame;
        odom.pose.pose.position.x = x;
        odom.pose.pose.position.y = y;
        odom.pose.pose.orientation.z = std::sin(theta / 2.0);
        odom.pose.pose.orientation.w = std::cos(theta / 2.0);
        odom.twist.twist.linear.x = v;
        odom.twist.twist.angular.z = omega;
        (void)dds_write(wOdom, &odom);
        geometry_msgs_msg_dds__Twist_ plan{};
        plan.linear.x = speed;  // straight ahead, blind to obstacles
        (void)dds_write(wIn, &plan);
    }
    dds_delete(participant);
    if (!csvPath.empty()) {
        std::FILE* f = std::fopen(csvPath.c_str(), "w");
        if (f == nullptr) return 1;
        std::fprintf(f, "# closest_m %.6f\ntime_s,v,omega\n", closest);
        for (const auto& row : received.log) std::fprintf(f, "%.6f,%.9g,%.9g\n", row[0] - t0, row[1], row[2]);
        std::fclose(f);
    }
    std::printf("earshot_fake_robot: %zu cmd_vel received, closest approach %.3f m\n", received.log.size(), closest);
    return 0;
}
