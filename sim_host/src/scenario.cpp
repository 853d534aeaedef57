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

#include "sim/rng.hpp"
#include "sim/toml_reader.hpp"

namespace sim {
namespace {

using Failure = TomlFailure;
using Reader = TomlReader;

void parseInto(const toml::table& root, const Reader& r, Scenario& s) {
    r.allowOnly(root,
                {"name", "description", "arena", "walls", "obstacles", "start", "route", "controller", "perturbation",
                 "audio", "metrics", "plant", "nominal", "imperfections", "robust"},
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
        r.allowOnly(*t,
                    {"integrator", "model", "mjcf", "wheel_base_m", "wheel_radius_m", "mass_kg", "robot_radius_m",
                     "actuator_gain", "max_torque_nm", "friction", "motor_inertia_kgm2", "timestep_s"},
                    "plant.");
        std::string integrator;
        if (const toml::node* n = r.optionalString(*t, "integrator", integrator, "plant.")) {
            r.require(integrator == "exact" || integrator == "semi-implicit-euler", n,
                      "plant.integrator must be \"exact\" or \"semi-implicit-euler\", not \"" + integrator + "\"");
            s.integrator = integrator == "exact" ? PlantIntegrator::Exact : PlantIntegrator::SemiImplicitEuler;
        }
        std::string model;
        if (const toml::node* n = r.optionalString(*t, "model", model, "plant.")) {
            r.require(model == "unicycle" || model == "mujoco", n,
                      "plant.model must be \"unicycle\" or \"mujoco\", not \"" + model + "\"");
            s.plant = model == "mujoco" ? PlantModel::Mujoco : PlantModel::Unicycle;
        }
        auto& m = s.mujoco;
        if (const toml::node* n = r.optionalString(*t, "mjcf", m.mjcf, "plant.")) {
            std::filesystem::path p(m.mjcf);
            if (p.is_relative()) {
                p = std::filesystem::path(r.path()).parent_path() / p;
            }
            m.mjcf = p.string();
            r.require(std::filesystem::is_regular_file(p), n, "plant.mjcf: no such file: " + m.mjcf);
        }
        m.wheelBaseM = r.number(*t, "wheel_base_m", m.wheelBaseM, "plant.");
        m.wheelRadiusM = r.number(*t, "wheel_radius_m", m.wheelRadiusM, "plant.");
        m.massKg = r.number(*t, "mass_kg", m.massKg, "plant.");
        m.robotRadiusM = r.number(*t, "robot_radius_m", m.robotRadiusM, "plant.");
        m.actuatorGain = r.number(*t, "actuator_gain", m.actuatorGain, "plant.");
        m.maxTorqueNm = r.number(*t, "max_torque_nm", m.maxTorqueNm, "plant.");
        m.friction = r.number(*t, "friction", m.friction, "plant.");
        m.timestepS = r.number(*t, "timestep_s", m.timestepS, "plant.");
        m.motorInertiaKgm2 = r.number(*t, "motor_inertia_kgm2", m.motorInertiaKgm2, "plant.");
        r.require(m.motorInertiaKgm2 >= 0.0 && m.motorInertiaKgm2 <= 10.0, t,
                  "plant.motor_inertia_kgm2 must be in [0, 10]");
        r.require(m.wheelBaseM > 0.05 && m.wheelBaseM <= 2.0, t, "plant.wheel_base_m must be in (0.05, 2]");
        r.require(m.wheelRadiusM > 0.01 && m.wheelRadiusM <= 0.5, t, "plant.wheel_radius_m must be in (0.01, 0.5]");
        r.require(m.massKg >= 1.0 && m.massKg <= 500.0, t, "plant.mass_kg must be in [1, 500]");
        r.require(m.robotRadiusM > 0.0 && m.robotRadiusM <= 1.0, t, "plant.robot_radius_m must be in (0, 1]");
        r.require(m.actuatorGain > 0.0 && m.maxTorqueNm > 0.0, t,
                  "plant.actuator_gain and plant.max_torque_nm must be > 0");
        r.require(m.friction > 0.0 && m.friction <= 5.0, t, "plant.friction must be in (0, 5]");
        r.require(m.timestepS >= 1e-4 && m.timestepS <= 0.01, t, "plant.timestep_s must be in [0.0001, 0.01]");
    }
    if (const auto* t = r.table(root, "imperfections")) {
        r.allowOnly(*t,
                    {"odom_position_sigma_m", "odom_heading_sigma_rad", "odom_speed_sigma_mps", "odom_latency_s",
                     "odom_dropout_probability", "odom_dropout_mean_s", "actuator_lag_s", "accel_limit_mps2",
                     "yaw_accel_limit_radps2", "deadband_mps", "deadband_radps"},
                    "imperfections.");
        auto& im = s.imperfections;
        // A number, or [lo, hi] drawn per trial.
        const auto drawn = [&](std::string_view key, double maxValue) {
            Drawn d;
            const std::string name = "imperfections." + std::string(key);
            if (const toml::node* n = t->get(key)) {
                if (n->as_array() != nullptr) {
                    const Point p = r.point(*n, name);
                    d = {p.x, p.y};
                } else {
                    const double v = r.number(*n, name);
                    d = {v, v};
                }
                r.require(
                    d.lo >= 0.0 && d.hi >= d.lo && d.hi <= maxValue, n,
                    name + " must be a number or a range [lo, hi] with 0 <= lo <= hi <= " + std::to_string(maxValue));
            }
            return d;
        };
        im.positionSigmaM = drawn("odom_position_sigma_m", 0.5);
        im.headingSigmaRad = drawn("odom_heading_sigma_rad", 0.5);
        im.speedSigmaMps = drawn("odom_speed_sigma_mps", 1.0);
        im.latencyS = drawn("odom_latency_s", 0.5);
        im.dropoutProbability = drawn("odom_dropout_probability", 0.5);
        im.lagS = drawn("actuator_lag_s", 1.0);
        im.dropoutMeanS = r.number(*t, "odom_dropout_mean_s", im.dropoutMeanS, "imperfections.");
        im.accelLimitMps2 = r.number(*t, "accel_limit_mps2", im.accelLimitMps2, "imperfections.");
        im.yawAccelLimitRadps2 = r.number(*t, "yaw_accel_limit_radps2", im.yawAccelLimitRadps2, "imperfections.");
        im.deadbandMps = r.number(*t, "deadband_mps", im.deadbandMps, "imperfections.");
        im.deadbandRadps = r.number(*t, "deadband_radps", im.deadbandRadps, "imperfections.");
        r.require(im.dropoutMeanS > 0.0 && im.dropoutMeanS <= 10.0, t,
                  "imperfections.odom_dropout_mean_s must be in (0, 10]");
        r.require(im.accelLimitMps2 >= 0.0 && im.yawAccelLimitRadps2 >= 0.0, t,
                  "imperfections rate limits must be >= 0 (0: none)");
        r.require(im.deadbandMps >= 0.0 && im.deadbandMps <= 0.5 && im.deadbandRadps >= 0.0 && im.deadbandRadps <= 0.5,
                  t, "imperfections dead-bands must be in [0, 0.5]");
        r.require(s.plant == PlantModel::Mujoco ||
                      (im.lagS.hi == 0.0 && im.accelLimitMps2 == 0.0 && im.yawAccelLimitRadps2 == 0.0 &&
                       im.deadbandMps == 0.0 && im.deadbandRadps == 0.0),
                  t, "drive imperfections (actuator_lag_s, rate limits, dead-bands) need [plant] model = \"mujoco\"");
    }
    if (const auto* t = r.table(root, "robust")) {
        r.allowOnly(*t,
                    {"enabled", "margin", "position_error_m", "heading_error_rad", "speed_error_mps", "lag_s",
                     "estimator_gain"},
                    "robust.");
        auto& rb = s.robust;
        rb.enabled = r.boolean(*t, "enabled", rb.enabled, "robust.");
        rb.margin = r.boolean(*t, "margin", rb.margin, "robust.");
        rb.positionErrorM = r.number(*t, "position_error_m", rb.positionErrorM, "robust.");
        rb.headingErrorRad = r.number(*t, "heading_error_rad", rb.headingErrorRad, "robust.");
        rb.speedErrorMps = r.number(*t, "speed_error_mps", rb.speedErrorMps, "robust.");
        rb.lagS = r.number(*t, "lag_s", rb.lagS, "robust.");
        rb.estimatorGain = r.number(*t, "estimator_gain", rb.estimatorGain, "robust.");
        r.require(rb.positionErrorM <= 1.0 && rb.headingErrorRad <= 1.0 && rb.speedErrorMps <= 2.0 && rb.lagS <= 1.0, t,
                  "robust bounds must be <= 1 m, 1 rad, 2 m/s, 1 s (< 0: from the imperfections)");
        r.require(rb.estimatorGain > 0.0 && rb.estimatorGain <= 1.0, t, "robust.estimator_gain must be in (0, 1]");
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
    if (s.plant == PlantModel::Mujoco) {
        // Radii and the wall clearance are configuration-space sizes: the robot's footprint must
        // fit inside them.
        for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
            r.require(s.obstacles[i].radiusM > s.mujoco.robotRadiusM + 0.01, root.get("obstacles"),
                      "[plant] model = \"mujoco\": obstacles[" + std::to_string(i) +
                          "].radius_m must exceed plant.robot_radius_m + 0.01 (radii include the robot's size)");
        }
        r.require(s.controller.wallClearanceM >= s.mujoco.robotRadiusM + 0.01, root.get("plant"),
                  "[plant] model = \"mujoco\": controller.wall_clearance_m must be at least plant.robot_radius_m + "
                  "0.01 (it is the robot's radius plus the wall's half thickness)");
    }
    if (const toml::node* n = root.get("imperfections")) {
        const ImperfectionSpec& im = s.imperfections;
        // The estimate predicts over the latency with the commands it keeps (8 ticks).
        r.require(im.latencyS.hi <= 7.0 * s.controller.dtS + 1e-12, n,
                  "imperfections.odom_latency_s must be at most 7 control periods (controller.dt_s)");
        r.require(im.accelLimitMps2 == 0.0 || im.accelLimitMps2 >= s.controller.aMax, n,
                  "imperfections.accel_limit_mps2 below controller.a_max_mps2: the drive could not brake as "
                  "planned (the robust margin does not cover it)");
        r.require(im.yawAccelLimitRadps2 == 0.0 || im.yawAccelLimitRadps2 * s.controller.dtS >= s.controller.omegaMax,
                  n,
                  "imperfections.yaw_accel_limit_radps2 must reach controller.omega_max_radps within one "
                  "period (the robust margin does not cover a slower turn)");
    }
}

}  // namespace

bool ImperfectionSpec::any() const {
    return positionSigmaM.hi > 0.0 || headingSigmaRad.hi > 0.0 || speedSigmaMps.hi > 0.0 || latencyS.hi > 0.0 ||
           dropoutProbability.hi > 0.0 || lagS.hi > 0.0 || accelLimitMps2 > 0.0 || yawAccelLimitRadps2 > 0.0 ||
           deadbandMps > 0.0 || deadbandRadps > 0.0;
}

TrialImperfections drawImperfections(const ImperfectionSpec& spec, std::uint64_t seed) {
    // Its own stream: the imperfections never change the obstacles a seed draws.
    std::uint64_t mixed = seed ^ 0x5eed1337c0ffee00ULL;
    Rng rng(splitMix64(mixed));
    const auto draw = [&](const Drawn& d) { return d.fixed() ? d.lo : rng.uniform(d.lo, d.hi); };
    TrialImperfections t;
    t.positionSigmaM = draw(spec.positionSigmaM);
    t.headingSigmaRad = draw(spec.headingSigmaRad);
    t.speedSigmaMps = draw(spec.speedSigmaMps);
    t.latencyS = draw(spec.latencyS);
    t.dropoutProbability = draw(spec.dropoutProbability);
    t.lagS = draw(spec.lagS);
    t.dropoutMeanS = spec.dropoutMeanS;
    t.accelLimitMps2 = spec.accelLimitMps2;
    t.yawAccelLimitRadps2 = spec.yawAccelLimitRadps2;
    t.deadbandMps = spec.deadbandMps;
    t.deadbandRadps = spec.deadbandRadps;
    t.seed = rng.next();
    return t;
}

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
