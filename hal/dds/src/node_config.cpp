// SPDX-License-Identifier: MIT
#include "hal_dds/node_config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/controllers.hpp"
#include "sim/loop_config.hpp"
#include "sim/toml_reader.hpp"

namespace hal::dds {
namespace {

using sim::TomlFailure;
using sim::TomlReader;

TopicQos readQos(const TomlReader& r, const toml::table& t, const std::string& prefix, TopicQos qos) {
    r.allowOnly(t, {"reliability", "durability", "depth"}, prefix);
    std::string value;
    if (const toml::node* n = r.optionalString(t, "reliability", value, prefix)) {
        r.require(value == "reliable" || value == "best_effort", n,
                  prefix + "reliability must be \"reliable\" or \"best_effort\", not \"" + value + "\"");
        qos.reliability = value == "reliable" ? Reliability::Reliable : Reliability::BestEffort;
    }
    if (const toml::node* n = r.optionalString(t, "durability", value, prefix)) {
        r.require(value == "volatile" || value == "transient_local", n,
                  prefix + "durability must be \"volatile\" or \"transient_local\", not \"" + value + "\"");
        qos.durability = value == "volatile" ? Durability::Volatile : Durability::TransientLocal;
    }
    qos.depth = static_cast<int>(r.integer(t, "depth", qos.depth, prefix));
    r.require(qos.depth >= 1 && qos.depth <= 1000, t.get("depth") != nullptr ? t.get("depth") : &t,
              prefix + "depth must be in [1, 1000]");
    return qos;
}

/// A ROS topic name: letters, digits, '_' and '/', not starting with a digit; "" turns it off.
bool validTopicName(const std::string& name) {
    if (name.empty()) return true;
    if (name.front() >= '0' && name.front() <= '9') return false;
    for (const char c : name) {
        const bool ok =
            (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
        if (!ok) return false;
    }
    return name.find("//") == std::string::npos && name.back() != '/';
}

/// The node to blame for a bad value of `key`: the key itself when present, else its table.
const toml::node* at(const toml::table& t, std::string_view key) {
    const toml::node* n = t.get(key);
    return n != nullptr ? n : &t;
}

void parseInto(const toml::table& root, const TomlReader& r, NodeConfig& c) {
    r.allowOnly(root, {"node", "topics", "types", "qos", "frames", "inputs", "audio"}, "");
    const toml::table* node = r.table(root, "node");
    r.require(node != nullptr, &root, "missing table [node] (site, controller)");
    r.allowOnly(*node,
                {"domain_id", "rate_hz", "controller", "site", "realtime_priority", "cpu", "diagnostics_rate_hz"},
                "node.");
    c.domainId = static_cast<int>(r.integer(*node, "domain_id", c.domainId, "node."));
    r.require(c.domainId >= 0 && c.domainId <= 232, at(*node, "domain_id"), "node.domain_id must be in [0, 232]");
    c.rateHz = r.number(*node, "rate_hz", c.rateHz, "node.");
    r.require(c.rateHz >= 1.0 && c.rateHz <= 1000.0, at(*node, "rate_hz"), "node.rate_hz must be in [1, 1000]");
    c.diagnosticsRateHz = r.number(*node, "diagnostics_rate_hz", c.diagnosticsRateHz, "node.");
    r.require(c.diagnosticsRateHz > 0.0 && c.diagnosticsRateHz <= c.rateHz, at(*node, "diagnostics_rate_hz"),
              "node.diagnostics_rate_hz must be in (0, rate_hz]");
    if (const toml::node* n = r.optionalString(*node, "controller", c.controller, "node.")) {
        const int index = sim::findController(c.controller);
        r.require(index >= 0 && c.controller != "nominal", n,
                  "node.controller must be circular, elliptical, circular-plus or elliptical-plus, not \"" +
                      c.controller + "\"");
    }
    c.realtimePriority = static_cast<int>(r.integer(*node, "realtime_priority", c.realtimePriority, "node."));
    r.require(c.realtimePriority >= 0 && c.realtimePriority <= 99, at(*node, "realtime_priority"),
              "node.realtime_priority must be in [0, 99]");
    c.cpu = static_cast<int>(r.integer(*node, "cpu", c.cpu, "node."));
    r.require(c.cpu >= -1 && c.cpu < 1024, at(*node, "cpu"), "node.cpu must be -1 (any) or a CPU number");
    std::string site;
    const toml::node* siteNode = r.optionalString(*node, "site", site, "node.");
    r.require(siteNode != nullptr, node, "missing key 'node.site' (a scenario file with the site's obstacles)");
    std::filesystem::path sitePath(site);
    if (sitePath.is_relative()) {
        sitePath = std::filesystem::path(r.path()).parent_path() / sitePath;
    }
    std::string siteError;
    if (!sim::loadScenario(sitePath.string(), c.site, siteError)) {
        r.fail(siteNode, "node.site: " + siteError);
    }

    struct Named {
        const char* key;
        TopicConfig* topic;
        bool required;
    };
    const Named topics[] = {{"cmd_vel_in", &c.cmdVelIn, true}, {"odom", &c.odom, true},
                            {"scan", &c.scan, false},          {"cmd_vel", &c.cmdVel, true},
                            {"risk", &c.risk, false},          {"diagnostics", &c.diagnostics, false}};
    if (const toml::table* t = r.table(root, "topics")) {
        r.allowOnly(*t, {"cmd_vel_in", "odom", "scan", "cmd_vel", "risk", "diagnostics"}, "topics.");
        for (const Named& n : topics) {
            if (const toml::node* v = r.optionalString(*t, n.key, n.topic->name, "topics.")) {
                r.require(validTopicName(n.topic->name), v,
                          std::string("topics.") + n.key + ": \"" + n.topic->name + "\" is not a ROS topic name");
                r.require(!n.required || !n.topic->name.empty(), v,
                          std::string("topics.") + n.key + " must not be empty");
            }
        }
    }
    if (const toml::table* t = r.table(root, "qos")) {
        r.allowOnly(*t, {"cmd_vel_in", "odom", "scan", "cmd_vel", "risk", "diagnostics"}, "qos.");
        for (const Named& n : topics) {
            if (const toml::node* q = t->get(n.key)) {
                const toml::table* qt = q->as_table();
                r.require(qt != nullptr, q, std::string("'qos.") + n.key + "' must be a table");
                n.topic->qos = readQos(r, *qt, std::string("qos.") + n.key + ".", n.topic->qos);
                // A transient-local input would hand over old samples as fresh ones (staleness
                // is judged by receipt time).
                const bool input = n.topic == &c.cmdVelIn || n.topic == &c.odom || n.topic == &c.scan;
                r.require(!input || n.topic->qos.durability == Durability::Volatile, at(*qt, "durability"),
                          std::string("qos.") + n.key + ".durability must be \"volatile\" for an input");
            }
        }
    }
    if (const toml::table* t = r.table(root, "types")) {
        r.allowOnly(*t, {"cmd_vel_in", "cmd_vel"}, "types.");
        for (const auto& [key, stamped] : {std::pair<const char*, bool*>{"cmd_vel_in", &c.cmdVelInStamped},
                                           std::pair<const char*, bool*>{"cmd_vel", &c.cmdVelStamped}}) {
            std::string value;
            if (const toml::node* n = r.optionalString(*t, key, value, "types.")) {
                r.require(
                    value == "Twist" || value == "TwistStamped", n,
                    std::string("types.") + key + " must be \"Twist\" or \"TwistStamped\", not \"" + value + "\"");
                *stamped = value == "TwistStamped";
            }
        }
    }
    if (const toml::table* t = r.table(root, "frames")) {
        r.allowOnly(*t, {"odom", "base"}, "frames.");
        (void)r.optionalString(*t, "odom", c.odomFrame, "frames.");
        (void)r.optionalString(*t, "base", c.baseFrame, "frames.");
    }
    if (const toml::table* t = r.table(root, "inputs")) {
        r.allowOnly(*t,
                    {"odom_timeout_s", "cmd_vel_timeout_s", "scan_timeout_s", "v_max_mps", "v_reverse_max_mps",
                     "speed_time_constant_s"},
                    "inputs.");
        c.odomTimeoutS = r.number(*t, "odom_timeout_s", c.odomTimeoutS, "inputs.");
        c.cmdVelTimeoutS = r.number(*t, "cmd_vel_timeout_s", c.cmdVelTimeoutS, "inputs.");
        c.scanTimeoutS = r.number(*t, "scan_timeout_s", c.scanTimeoutS, "inputs.");
        c.vMaxMps = r.number(*t, "v_max_mps", c.vMaxMps, "inputs.");
        c.vReverseMaxMps = r.number(*t, "v_reverse_max_mps", c.vReverseMaxMps, "inputs.");
        c.speedTimeConstantS = r.number(*t, "speed_time_constant_s", c.speedTimeConstantS, "inputs.");
        r.require(c.vMaxMps > 0.0 && c.vMaxMps <= 5.0, at(*t, "v_max_mps"), "inputs.v_max_mps must be in (0, 5]");
        r.require(c.vReverseMaxMps >= 0.0 && c.vReverseMaxMps <= 5.0, at(*t, "v_reverse_max_mps"),
                  "inputs.v_reverse_max_mps must be in [0, 5]");
        r.require(c.speedTimeConstantS >= 0.0 && c.speedTimeConstantS <= 5.0, at(*t, "speed_time_constant_s"),
                  "inputs.speed_time_constant_s must be in [0, 5]");
    }
    {
        // Checked with or without an [inputs] table: a rate_hz alone can make a default too short.
        const double period = 1.0 / c.rateHz;
        const toml::table* t = r.table(root, "inputs");
        for (const auto& [key, value] : {std::pair<const char*, double>{"odom_timeout_s", c.odomTimeoutS},
                                         std::pair<const char*, double>{"cmd_vel_timeout_s", c.cmdVelTimeoutS},
                                         std::pair<const char*, double>{"scan_timeout_s", c.scanTimeoutS}}) {
            r.require(value >= period && value <= 10.0, t != nullptr ? at(*t, key) : at(*node, "rate_hz"),
                      std::string("inputs.") + key + " must be in [1 / node.rate_hz, 10] s");
        }
    }
    if (const toml::table* t = r.table(root, "audio")) {
        r.allowOnly(*t, {"source", "device", "rate_hz", "channels", "detector", "risk"}, "audio.");
        std::string value;
        if (const toml::node* n = r.optionalString(*t, "source", value, "audio.")) {
            r.require(value == "none" || value == "alsa", n,
                      "audio.source must be \"none\" or \"alsa\", not \"" + value + "\"");
            c.audio.source = value == "alsa" ? AudioInput::Alsa : AudioInput::None;
        }
        (void)r.optionalString(*t, "device", c.audio.device, "audio.");
        r.require(!c.audio.device.empty(), at(*t, "device"), "audio.device must not be empty");
        c.audio.rateHz = static_cast<int>(r.integer(*t, "rate_hz", c.audio.rateHz, "audio."));
        r.require(c.audio.rateHz >= 8000 && c.audio.rateHz <= 48000, at(*t, "rate_hz"),
                  "audio.rate_hz must be in [8000, 48000]");
        c.audio.channels = static_cast<int>(r.integer(*t, "channels", c.audio.channels, "audio."));
        r.require(c.audio.channels >= 1 && c.audio.channels <= 8, at(*t, "channels"),
                  "audio.channels must be in [1, 8]");
        if (const toml::node* n = r.optionalString(*t, "detector", value, "audio.")) {
            r.require(value == "robust" || value == "paper", n,
                      "audio.detector must be \"robust\" or \"paper\", not \"" + value + "\"");
            c.audio.detector = value == "paper" ? DetectorChoice::Paper : DetectorChoice::Robust;
        }
        const double risk = r.number(*t, "risk", 0.0, "audio.");
        r.require(risk >= 0.0 && risk <= 1.0, at(*t, "risk"), "audio.risk must be in [0, 1]");
        c.audio.fixedRisk = static_cast<float>(risk);
    }
}

}  // namespace

bool parseNodeConfig(const std::string& text, const std::string& path, NodeConfig& out, std::string& error) {
    TomlReader reader(path);
    NodeConfig c;
    c.path = path;
    try {
        const toml::table root = toml::parse(text, path);
        parseInto(root, reader, c);
    } catch (const toml::parse_error& e) {
        std::string what(e.description());
        for (char& ch : what) {
            if (ch == '\n' || ch == '\r') ch = ' ';
        }
        error = path + ":" + std::to_string(e.source().begin.line) + ": " + what;
        return false;
    } catch (const TomlFailure& f) {
        error = f.message;
        return false;
    }
    out = std::move(c);
    return true;
}

bool loadNodeConfig(const std::string& path, NodeConfig& out, std::string& error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = path + ": cannot open the node's config file";
        return false;
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parseNodeConfig(text.str(), path, out, error);
}

earshot::app::LoopConfig nodeLoopConfig(const NodeConfig& c) {
    sim::Scenario site = c.site;
    site.controller.dtS = 1.0 / c.rateHz;
    site.nominal.external = true;
    site.nominal.commandTimeoutS = c.cmdVelTimeoutS;
    site.nominal.vMaxMps = c.vMaxMps;
    site.nominal.speedTimeConstantS = c.speedTimeConstantS;
    const int index = sim::findController(c.controller);
    earshot::app::LoopConfig config =
        sim::loopConfig(site, site.obstacles, sim::kControllers[static_cast<std::size_t>(index < 0 ? 3 : index)]);
    config.external.vReverseMaxMps = static_cast<float>(c.vReverseMaxMps);
    config.odometry.maxAgeUs = static_cast<std::uint32_t>(std::llround(c.odomTimeoutS * 1e6));
    // Odometry may arrive slower than the loop runs: a repeated sample is stale only once it
    // is older than the timeout, so the repeat count allows every tick of that window.
    config.odometry.staleTicks = static_cast<int>(std::ceil(c.odomTimeoutS * c.rateHz)) + 1;
    return config;
}

}  // namespace hal::dds
