// SPDX-License-Identifier: MIT
// Scenario TOML reader: every key is checked (unknown keys and wrong types are errors naming
// the file and line), values are range-checked, referenced files must exist.
#include "sim/scenario.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include <toml++/toml.h>

#include "sim/toml_reader.hpp"

namespace sim {
namespace {

using Failure = TomlFailure;
using Reader = TomlReader;

void parseInto(const toml::table& root, const Reader& r, Scenario& s) {
    r.allowOnly(root,
                {"name", "description", "arena", "walls", "obstacles", "start", "route", "controller", "perturbation",
                 "audio", "metrics", "plant", "nominal"},
                "");
    (void)r.optionalString(root, "name", s.name, "");
    (void)r.optionalString(root, "description", s.description, "");
    if (s.name.empty()) {
        s.name = std::filesystem::path(r.path()).stem().string();
    }

    if (const auto* t = r.table(root, "arena")) {
        r.allowOnly(*t, {"width_m", "height_m", "boundary_walls"}, "arena.");
        s.arenaWidthM = r.number(*t, "width_m", s.arenaWidthM, "arena.");
        s.arenaHeightM = r.number(*t, "height_m", s.arenaHeightM, "arena.");
        s.boundaryWalls = r.boolean(*t, "boundary_walls", s.boundaryWalls, "arena.");
        r.require(s.arenaWidthM > 0.0 && s.arenaHeightM > 0.0, t, "arena width_m and height_m must be > 0");
    }
    if (s.boundaryWalls) {
        const double w = s.arenaWidthM;
        const double h = s.arenaHeightM;
        s.walls.push_back({{0, 0}, {w, 0}});
        s.walls.push_back({{w, 0}, {w, h}});
        s.walls.push_back({{w, h}, {0, h}});
        s.walls.push_back({{0, h}, {0, 0}});
    }
    if (const auto* walls = r.arrayOfTables(root, "walls")) {
        for (const auto& node : *walls) {
            const auto& t = *node.as_table();
            r.allowOnly(t, {"from", "to"}, "walls.");
            s.walls.push_back({r.point(t, "from", {}, "walls.", true), r.point(t, "to", {}, "walls.", true)});
        }
    }
    if (const auto* obstacles = r.arrayOfTables(root, "obstacles")) {
        for (const auto& node : *obstacles) {
            const auto& t = *node.as_table();
            r.allowOnly(t, {"center", "radius_m", "d_base_m"}, "obstacles.");
            ObstacleSpec o;
            o.center = r.point(t, "center", {}, "obstacles.", true);
            o.radiusM = r.number(t, "radius_m", o.radiusM, "obstacles.");
            o.dBaseM = r.number(t, "d_base_m", o.dBaseM, "obstacles.");
            r.require(o.radiusM > 0.0, &t, "obstacles.radius_m must be > 0");
            r.require(o.dBaseM >= 0.0, &t, "obstacles.d_base_m must be >= 0");
            s.obstacles.push_back(o);
        }
        r.require(s.obstacles.size() <= 16, obstacles, "at most 16 obstacles (the filter's capacity)");
    }
    if (const auto* t = r.table(root, "start")) {
        r.allowOnly(*t, {"position", "heading_rad", "speed_mps"}, "start.");
        const Point p = r.point(*t, "position", {s.startX, s.startY}, "start.");
        s.startX = p.x;
        s.startY = p.y;
        s.startThetaRad = r.number(*t, "heading_rad", s.startThetaRad, "start.");
        s.startVMps = r.number(*t, "speed_mps", s.startVMps, "start.");
    }
    const auto* route = r.table(root, "route");
    r.require(route != nullptr, &root, "missing table [route] (waypoints)");
    r.allowOnly(*route, {"waypoints", "reach_tolerance_m", "time_limit_s", "on_unreachable", "clearance_m"}, "route.");
    {
        const toml::node* n = route->get("waypoints");
        r.require(n != nullptr, route, "missing key 'route.waypoints'");
        const auto* a = n->as_array();
        r.require(a != nullptr && !a->empty(), n, "'route.waypoints' must be a non-empty array of [x, y] points");
        for (std::size_t i = 0; i < a->size(); ++i) {
            s.waypoints.push_back(r.point(*a->get(i), "route.waypoints[" + std::to_string(i) + "]"));
        }
        r.require(s.waypoints.size() <= 32, n, "at most 32 waypoints");
        s.reachToleranceM = r.number(*route, "reach_tolerance_m", s.reachToleranceM, "route.");
        s.timeLimitS = r.number(*route, "time_limit_s", s.timeLimitS, "route.");
        r.require(s.reachToleranceM > 0.0, route, "route.reach_tolerance_m must be > 0");
        r.require(s.timeLimitS > 0.0 && s.timeLimitS <= 3600.0, route, "route.time_limit_s must be in (0, 3600]");
        std::string policy;
        if (const toml::node* pn = r.optionalString(*route, "on_unreachable", policy, "route.")) {
            r.require(policy == "stop" || policy == "skip", pn,
                      "route.on_unreachable must be \"stop\" or \"skip\", not \"" + policy + "\"");
            s.onUnreachable = policy == "skip" ? UnreachablePolicy::Skip : UnreachablePolicy::Stop;
        }
        s.routeClearanceM = r.number(*route, "clearance_m", s.routeClearanceM, "route.");
        r.require(s.routeClearanceM >= 0.0 && s.routeClearanceM <= 1.0, route, "route.clearance_m must be in [0, 1]");
    }
    if (const auto* t = r.table(root, "controller")) {
        r.allowOnly(*t,
                    {"c1", "c2", "dt_s", "v_des_mps", "k1", "k2", "a_max_mps2", "omega_max_radps", "ellipse_aspect",
                     "wall_clearance_m", "inflation_rate_per_s", "qp_weight"},
                    "controller.");
        auto& c = s.controller;
        c.c1 = r.number(*t, "c1", c.c1, "controller.");
        c.c2 = r.number(*t, "c2", c.c2, "controller.");
        c.dtS = r.number(*t, "dt_s", c.dtS, "controller.");
        c.vDesMps = r.number(*t, "v_des_mps", c.vDesMps, "controller.");
        c.k1 = r.number(*t, "k1", c.k1, "controller.");
        c.k2 = r.number(*t, "k2", c.k2, "controller.");
        c.aMax = r.number(*t, "a_max_mps2", c.aMax, "controller.");
        c.omegaMax = r.number(*t, "omega_max_radps", c.omegaMax, "controller.");
        c.aspect = r.number(*t, "ellipse_aspect", c.aspect, "controller.");
        if (const toml::node* wn = t->get("qp_weight")) {
            const auto* a = wn->as_array();
            r.require(a != nullptr && a->size() == 2, wn, "'controller.qp_weight' must be [w_a, w_omega]");
            c.qpWeightA = r.number(*a->get(0), "controller.qp_weight[0]");
            c.qpWeightOmega = r.number(*a->get(1), "controller.qp_weight[1]");
            // The filter solves in float: keep the weights' ratio where its scaling stays exact enough.
            r.require(c.qpWeightA >= 1e-3 && c.qpWeightA <= 1e3 && c.qpWeightOmega >= 1e-3 && c.qpWeightOmega <= 1e3,
                      wn, "controller.qp_weight entries must be in [0.001, 1000]");
        }
        c.wallClearanceM = r.number(*t, "wall_clearance_m", c.wallClearanceM, "controller.");
        c.inflationRatePerS = r.number(*t, "inflation_rate_per_s", c.inflationRatePerS, "controller.");
        r.require(c.wallClearanceM > 0.0 && c.wallClearanceM < 2.0, t,
                  "controller.wall_clearance_m must be in (0, 2) m");
        r.require(c.inflationRatePerS > 0.0, t, "controller.inflation_rate_per_s must be > 0");
        r.require(c.c1 > 0.0 && c.c2 > 0.0, t, "controller c1 and c2 must be > 0");
        r.require(c.dtS >= 1e-4 && c.dtS <= 1.0, t, "controller.dt_s must be in [1e-4, 1] s");
        r.require(c.aMax > 0.0 && c.omegaMax > 0.0, t, "controller a_max_mps2 and omega_max_radps must be > 0");
        r.require(c.aspect >= 1.0, t, "controller.ellipse_aspect must be >= 1");
    }
    if (const auto* t = r.table(root, "perturbation")) {
        r.allowOnly(*t, {"center_factor"}, "perturbation.");
        s.perturbationFactor = r.number(*t, "center_factor", s.perturbationFactor, "perturbation.");
        r.require(s.perturbationFactor >= 0.0, t, "perturbation.center_factor must be >= 0");
    }
    if (const auto* t = r.table(root, "audio")) {
        r.allowOnly(*t, {"file", "offset_s", "timeline", "render", "sample_rate_hz", "snr_db", "blow_rate_hz", "seed"},
                    "audio.");
        auto& a = s.audio;
        const toml::node* fileNode = r.optionalString(*t, "file", a.file, "audio.");
        const toml::node* timelineNode = t->get("timeline");
        r.require(!(fileNode && timelineNode), t, "[audio] takes either 'file' or 'timeline', not both");
        a.offsetS = r.number(*t, "offset_s", a.offsetS, "audio.");
        r.require(a.offsetS >= 0.0, t, "audio.offset_s must be >= 0");
        std::string render;
        if (const toml::node* n = r.optionalString(*t, "render", render, "audio.")) {
            r.require(render == "synthetic" || render == "ideal", n,
                      "audio.render must be \"synthetic\" or \"ideal\", not \"" + render + "\"");
            a.render = render == "ideal" ? AudioRender::Ideal : AudioRender::Synthetic;
        }
        a.sampleRateHz = static_cast<int>(r.integer(*t, "sample_rate_hz", a.sampleRateHz, "audio."));
        r.require(a.sampleRateHz >= 8000 && a.sampleRateHz <= 48000, t,
                  "audio.sample_rate_hz must be in [8000, 48000]");
        a.snrDb = r.number(*t, "snr_db", a.snrDb, "audio.");
        a.blowRateHz = r.number(*t, "blow_rate_hz", a.blowRateHz, "audio.");
        r.require(a.blowRateHz > 0.0 && a.blowRateHz < 100.0, t, "audio.blow_rate_hz must be in (0, 100)");
        a.seed = static_cast<unsigned long long>(r.integer(*t, "seed", 1, "audio."));
        if (fileNode != nullptr) {
            a.kind = AudioKind::File;
            std::filesystem::path p(a.file);
            if (p.is_relative()) {
                p = std::filesystem::path(r.path()).parent_path() / p;
            }
            a.file = p.string();
            std::ifstream probe(a.file, std::ios::binary);
            r.require(static_cast<bool>(probe), fileNode, "audio file '" + a.file + "' cannot be opened");
        } else if (timelineNode != nullptr) {
            a.kind = AudioKind::Timeline;
            const auto* arr = timelineNode->as_array();
            r.require(arr != nullptr, timelineNode, "'audio.timeline' must be an array of [start_s, end_s] pairs");
            double lastEnd = 0.0;
            for (std::size_t i = 0; i < arr->size(); ++i) {
                const Point iv = r.point(*arr->get(i), "audio.timeline[" + std::to_string(i) + "]");
                r.require(
                    iv.x >= lastEnd && iv.y > iv.x, arr->get(i),
                    "audio.timeline intervals must be increasing, non-overlapping [start_s, end_s] with end > start");
                a.onIntervalsS.emplace_back(iv.x, iv.y);
                lastEnd = iv.y;
            }
        }
    }
    if (const auto* t = r.table(root, "plant")) {
        r.allowOnly(*t, {"integrator"}, "plant.");
        std::string integrator;
        if (const toml::node* n = r.optionalString(*t, "integrator", integrator, "plant.")) {
            r.require(integrator == "exact" || integrator == "semi-implicit-euler", n,
                      "plant.integrator must be \"exact\" or \"semi-implicit-euler\", not \"" + integrator + "\"");
            s.integrator = integrator == "exact" ? PlantIntegrator::Exact : PlantIntegrator::SemiImplicitEuler;
        }
    }
    if (const auto* t = r.table(root, "nominal")) {
        r.allowOnly(
            *t,
            {"source", "speed_mps", "rate_hz", "command_timeout_s", "v_max_mps", "speed_time_constant_s", "outages"},
            "nominal.");
        auto& n = s.nominal;
        std::string source;
        if (const toml::node* sn = r.optionalString(*t, "source", source, "nominal.")) {
            r.require(source == "tracker" || source == "external", sn,
                      "nominal.source must be \"tracker\" or \"external\", not \"" + source + "\"");
            n.external = source == "external";
        }
        n.speedMps = r.number(*t, "speed_mps", n.speedMps, "nominal.");
        n.rateHz = r.number(*t, "rate_hz", n.rateHz, "nominal.");
        n.commandTimeoutS = r.number(*t, "command_timeout_s", n.commandTimeoutS, "nominal.");
        n.vMaxMps = r.number(*t, "v_max_mps", n.vMaxMps, "nominal.");
        n.speedTimeConstantS = r.number(*t, "speed_time_constant_s", n.speedTimeConstantS, "nominal.");
        r.require(n.speedMps < 0.0 || n.speedMps <= 5.0, t, "nominal.speed_mps must be <= 5 (or < 0: v_des_mps)");
        r.require(n.rateHz >= 0.1 && n.rateHz <= 1000.0, t, "nominal.rate_hz must be in [0.1, 1000]");
        r.require(n.commandTimeoutS > 0.0 && n.commandTimeoutS <= 10.0, t,
                  "nominal.command_timeout_s must be in (0, 10]");
        r.require(n.vMaxMps > 0.0 && n.vMaxMps <= 5.0, t, "nominal.v_max_mps must be in (0, 5]");
        r.require(n.speedTimeConstantS >= 0.0 && n.speedTimeConstantS <= 5.0, t,
                  "nominal.speed_time_constant_s must be in [0, 5]");
        if (const toml::node* on = t->get("outages")) {
            const auto* arr = on->as_array();
            r.require(arr != nullptr, on, "'nominal.outages' must be an array of [start_s, end_s] pairs");
            double lastEnd = 0.0;
            for (std::size_t i = 0; i < arr->size(); ++i) {
                const Point iv = r.point(*arr->get(i), "nominal.outages[" + std::to_string(i) + "]");
                r.require(iv.x >= lastEnd && iv.y > iv.x, arr->get(i),
                          "nominal.outages intervals must be increasing, non-overlapping [start_s, end_s] with "
                          "end > start");
                n.outagesS.emplace_back(iv.x, iv.y);
                lastEnd = iv.y;
            }
        }
    }
    if (const auto* t = r.table(root, "metrics")) {
        r.allowOnly(
            *t,
            {"deadlock_speed_mps", "deadlock_time_s", "wall_contact_distance_m", "substeps", "violation_tolerance_m"},
            "metrics.");
        auto& m = s.metrics;
        m.deadlockSpeedMps = r.number(*t, "deadlock_speed_mps", m.deadlockSpeedMps, "metrics.");
        m.deadlockTimeS = r.number(*t, "deadlock_time_s", m.deadlockTimeS, "metrics.");
        m.wallContactDistanceM = r.number(*t, "wall_contact_distance_m", m.wallContactDistanceM, "metrics.");
        m.violationToleranceM = r.number(*t, "violation_tolerance_m", m.violationToleranceM, "metrics.");
        r.require(m.violationToleranceM >= 0.0 && m.violationToleranceM <= 0.01, t,
                  "metrics.violation_tolerance_m must be in [0, 0.01]");
        m.substeps = static_cast<int>(r.integer(*t, "substeps", m.substeps, "metrics."));
        r.require(m.substeps >= 1 && m.substeps <= 1000, t, "metrics.substeps must be in [1, 1000]");
        r.require(m.deadlockTimeS > 0.0 && m.deadlockSpeedMps >= 0.0, t,
                  "metrics deadlock thresholds must be positive");
    }
}

}  // namespace

bool parseScenario(const std::string& text, const std::string& path, Scenario& out, std::string& error) {
    Reader reader(path);
    Scenario s;
    s.path = path;
    try {
        const toml::table root = toml::parse(text, path);
        parseInto(root, reader, s);
    } catch (const toml::parse_error& e) {
        // toml++ descriptions can span lines; errors here are one line (found by fuzz_scenario).
        std::string what(e.description());
        for (char& c : what) {
            if (c == '\n' || c == '\r') c = ' ';
        }
        error = path + ":" + std::to_string(e.source().begin.line) + ": " + what;
        return false;
    } catch (const Failure& f) {
        error = f.message;
        return false;
    }
    out = std::move(s);
    return true;
}

bool loadScenario(const std::string& path, Scenario& out, std::string& error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = path + ": cannot open scenario file";
        return false;
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parseScenario(text.str(), path, out, error);
}

}  // namespace sim
