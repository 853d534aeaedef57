// SPDX-License-Identifier: MIT
// earshot-node --config FILE [--domain-id N] [--duration S] [--stats-json FILE]: the safety filter between a
// planner's cmd_vel and the drive, over DDS with ROS 2 wire types (docs/robot.md). Runs until
// SIGINT or SIGTERM (or for S seconds), then prints one line of loop statistics.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>

#include "hal_dds/node.hpp"
#include "hal_host/atomic_file.hpp"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

std::string statsJson(const hal::dds::NodeStatus& s, double rateHz) {
    const auto& t = s.timing;
    const auto& f = s.faults;
    const auto& c = s.counters;
    nlohmann::ordered_json j;
    j["rate_hz"] = rateHz;
    j["ticks"] = c.ticks;
    j["period_mean_us"] = t.periodMeanUs;
    j["jitter_p50_us"] = t.jitterP50Us;
    j["jitter_p99_us"] = t.jitterP99Us;
    j["jitter_max_us"] = t.jitterMaxUs;
    j["lateness_p99_us"] = t.latenessP99Us;
    j["lateness_max_us"] = t.latenessMaxUs;
    j["exec_p50_us"] = t.execP50Us;
    j["exec_p99_us"] = t.execP99Us;
    j["exec_max_us"] = t.execMaxUs;
    j["overruns"] = t.overruns;
    j["odom_received"] = c.odomReceived;
    j["odom_rejected"] = c.odomRejected;
    j["cmd_received"] = c.cmdReceived;
    j["cmd_rejected"] = c.cmdRejected;
    j["cmd_ignored_components"] = c.cmdIgnoredComponents;
    j["scans_received"] = c.scansReceived;
    j["scans_malformed"] = c.scansMalformed;
    j["commands_published"] = c.commandsPublished;
    j["publish_skipped"] = c.publishSkipped;
    j["write_errors"] = c.writeErrors;
    j["odom_faults"] =
        f.odometry.notReady + f.odometry.stale + f.odometry.invalid + f.odometry.error + f.odometry.implausible;
    j["cmd_faults"] = f.command.notReady + f.command.stale + f.command.invalid + f.command.error;
    j["audio_overruns"] = s.audioOverruns;
    j["audio_missing_samples"] = s.audioMissingSamples;
    return j.dump(2) + "\n";
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot-node: the Earshot safety filter as a ROS 2-compatible DDS node"};
    std::string configPath;
    double durationS = 0.0;
    std::string statsPath;
    int domainId = -1;
    app.add_option("--config", configPath, "the node's TOML config (docs/robot.md)")->required();
    app.add_option("--duration", durationS, "stop after this many seconds (default: run until SIGINT/SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--stats-json", statsPath, "write the loop statistics here when stopping");
    app.add_option("--domain-id", domainId, "DDS domain id (overrides node.domain_id)")->check(CLI::Range(0, 232));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "earshot-node: %s\n", e.what());
        return 2;
    }

    hal::dds::NodeConfig config;
    std::string error;
    if (!hal::dds::loadNodeConfig(configPath, config, error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    if (domainId >= 0) config.domainId = domainId;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const auto t0 = std::chrono::steady_clock::now();
    hal::dds::Node node(config);
    if (!node.start(error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    if (!node.warning().empty()) std::fprintf(stderr, "%s\n", node.warning().c_str());
    const double startS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("earshot-node: running %s at %.0f Hz%s on domain %d (rt/%s -> rt/%s), started in %.3f s\n",
                config.controller.c_str(), config.rateHz, node.realtime() ? " (SCHED_FIFO)" : "", config.domainId,
                config.cmdVelIn.name.c_str(), config.cmdVel.name.c_str(), startS);
    std::fflush(stdout);
    while (!g_stop.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (durationS > 0.0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= durationS)
            break;
    }
    node.stop();
    const hal::dds::NodeStatus s = node.status();
    std::printf(
        "earshot-node: %llu ticks, period mean %.1f us, jitter p50 %u us p99 %u us max %u us, "
        "exec p99 %u us, %llu overruns\n",
        static_cast<unsigned long long>(s.counters.ticks), s.timing.periodMeanUs, s.timing.jitterP50Us,
        s.timing.jitterP99Us, s.timing.jitterMaxUs, s.timing.execP99Us,
        static_cast<unsigned long long>(s.timing.overruns));
    if (!statsPath.empty()) {
        std::string why;
        if (!hal::host::writeFileAtomic(statsPath, statsJson(s, config.rateHz), why)) {
            std::fprintf(stderr, "earshot-node: %s\n", why.c_str());
            return 1;
        }
    }
    return 0;
}
