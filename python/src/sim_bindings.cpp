// SPDX-License-Identifier: MIT
// earshot._earshot.sim.run: the study `earshot-sim run` makes (sim::runScenarioStudy, the same
// function the command line calls), with its JSON summary text, per-trial metrics and, for the
// trials asked for, every tick's telemetry record as arrays (kept in memory, not in CSV files).
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "hal/telemetry.hpp"
#include "hal_host/unicycle_flow.hpp"
#include "sim/controllers.hpp"
#include "sim/rng.hpp"
#include "sim/run_study.hpp"
#include "sim/summary.hpp"

namespace earshot_py {
namespace {

/// The vector's buffer as an array of `shape`, without a copy: the array owns the vector.
template <class T>
py::array_t<T> adopt(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
    auto* owned = new std::vector<T>(std::move(values));
    const py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(std::move(shape), owned->data(), owner);
}

/// Every record of one trial, column by column (the CSV trace's columns, and a few more).
class TraceRecorder final : public hal::Telemetry {
public:
    explicit TraceRecorder(int barriers) : barriers_(barriers) {}

    [[nodiscard]] hal::Status publish(const hal::TelemetryRecord& r) override {
        timeUs_.push_back(r.timeUs);
        tick_.push_back(r.tick);
        const float row[] = {r.state.x,  r.state.y, r.state.v, r.state.theta, r.uNom.x(),
                             r.uNom.y(), r.u.x(),   r.u.y(),   r.risk};
        scalars_.insert(scalars_.end(), std::begin(row), std::end(row));
        waypoint_.push_back(r.waypointIndex);
        routeStatus_.push_back(r.routeStatus);
        filterStatus_.push_back(r.filterStatus);
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int i = 0; i < barriers_; ++i) {
            if (i < r.barrierCount) {
                const hal::BarrierTelemetry& b = r.barriers[static_cast<std::size_t>(i)];
                const float cols[] = {b.h1, b.h2, b.lgH2.x(), b.lgH2.y(), b.rhs};
                barrier_.insert(barrier_.end(), std::begin(cols), std::end(cols));
            } else {
                barrier_.insert(barrier_.end(), 5, nan);  // no barrier this tick (nominal, braking)
            }
        }
        return hal::Status::Ok;
    }

    /// The columns as arrays (the recorder's buffers move into them: call once).
    [[nodiscard]] py::dict arrays() {
        const auto n = static_cast<py::ssize_t>(tick_.size());
        const auto m = static_cast<py::ssize_t>(barriers_);
        py::dict d;
        py::array_t<double> t(n);
        for (py::ssize_t k = 0; k < n; ++k) t.mutable_data()[k] = static_cast<double>(timeUs_[k]) * 1e-6;
        d["t_s"] = t;
        d["time_us"] = adopt(std::move(timeUs_), {n});
        d["tick"] = adopt(std::move(tick_), {n});
        const py::array_t<float> all = adopt(std::move(scalars_), {n, py::ssize_t{9}});
        const py::object slice = py::module_::import("builtins").attr("slice");
        const py::object every = slice(py::none());
        const auto cols = [&](int a, int b) { return all[py::make_tuple(every, slice(a, b))]; };
        d["state"] = cols(0, 4);
        d["u_nom"] = cols(4, 6);
        d["u"] = cols(6, 8);
        d["z"] = all[py::make_tuple(every, 8)];
        d["waypoint_index"] = adopt(std::move(waypoint_), {n});
        d["route_status"] = adopt(std::move(routeStatus_), {n});
        d["filter_status"] = adopt(std::move(filterStatus_), {n});
        const py::array_t<float> b = adopt(std::move(barrier_), {n, m, py::ssize_t{5}});
        d["h1"] = b[py::make_tuple(every, every, 0)];
        d["h2"] = b[py::make_tuple(every, every, 1)];
        d["lg_h2"] = b[py::make_tuple(every, every, slice(2, 4))];
        d["rhs"] = b[py::make_tuple(every, every, 4)];
        return d;
    }

private:
    int barriers_;
    std::vector<std::uint64_t> timeUs_;
    std::vector<std::uint32_t> tick_;
    std::vector<float> scalars_;
    std::vector<std::int32_t> waypoint_;
    std::vector<std::uint8_t> routeStatus_;
    std::vector<std::uint8_t> filterStatus_;
    std::vector<float> barrier_;
};

template <class T, class Get>
py::array_t<T> perTrial(const std::vector<sim::TrialMetrics>& trials, Get get) {
    py::array_t<T> a(static_cast<py::ssize_t>(trials.size()));
    T* p = a.mutable_data();
    for (const sim::TrialMetrics& t : trials) *p++ = static_cast<T>(get(t));
    return a;
}

/// Every per-trial field of the JSON (and the audio fault ticks) as arrays; NaN and inf stay.
py::dict trialArrays(const std::vector<sim::TrialMetrics>& trials) {
    using M = sim::TrialMetrics;
    py::dict d;
    d["trial"] = perTrial<std::int32_t>(trials, [](const M& t) { return t.trial; });
    d["seed"] = perTrial<std::uint64_t>(trials, [](const M& t) { return t.seed; });
    d["success"] = perTrial<bool>(trials, [](const M& t) { return t.success; });
    d["deadlock"] = perTrial<bool>(trials, [](const M& t) { return t.deadlock; });
    d["completion_time_s"] = perTrial<double>(trials, [](const M& t) { return t.completionTimeS; });
    d["path_length_m"] = perTrial<double>(trials, [](const M& t) { return t.pathLengthM; });
    d["min_signed_distance_m"] = perTrial<double>(trials, [](const M& t) { return t.minSignedDistanceM; });
    d["violation_time_s"] = perTrial<double>(trials, [](const M& t) { return t.violationTimeS; });
    d["min_signed_distance_inflated_m"] =
        perTrial<double>(trials, [](const M& t) { return t.minSignedDistanceInflatedM; });
    d["violation_time_inflated_s"] = perTrial<double>(trials, [](const M& t) { return t.violationTimeInflatedS; });
    d["deadlock_start_s"] = perTrial<double>(trials, [](const M& t) { return t.deadlockStartS; });
    d["final_goal_distance_m"] = perTrial<double>(trials, [](const M& t) { return t.finalGoalDistanceM; });
    d["waypoints_reached"] = perTrial<std::int32_t>(trials, [](const M& t) { return t.waypointsReached; });
    d["unreachable"] = perTrial<bool>(trials, [](const M& t) { return t.unreachable; });
    d["unreachable_at_s"] = perTrial<double>(trials, [](const M& t) { return t.unreachableAtS; });
    d["waypoints_skipped"] = perTrial<std::int32_t>(trials, [](const M& t) { return t.waypointsSkipped; });
    d["qp_infeasible_steps"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.qpInfeasibleSteps; });
    d["invalid_input_steps"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.invalidInputSteps; });
    d["wall_contacts"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.wallContacts; });
    d["ticks"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.ticks; });
    d["audio_fault_ticks"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.audioFaultTicks; });
    d["command_lost_ticks"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.commandLostTicks; });
    d["contacts"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.contacts; });
    d["contact_depth_max_m"] = perTrial<double>(trials, [](const M& t) { return t.contactDepthMaxM; });
    d["contact_time_s"] = perTrial<double>(trials, [](const M& t) { return t.contactTimeS; });
    d["robust_margin_m"] = perTrial<double>(trials, [](const M& t) { return t.robustMarginM; });
    d["odometry_lost_ticks"] = perTrial<std::uint32_t>(trials, [](const M& t) { return t.odometryLostTicks; });
    return d;
}

py::dict riskArrays(sim::RiskTimeline& risk) {
    py::dict d;
    const auto ticks = static_cast<py::ssize_t>(risk.zAtTick.size());
    const auto faulted = static_cast<py::ssize_t>(risk.faultedAtTick.size());
    d["z"] = adopt(std::move(risk.zAtTick), {ticks});
    d["faulted"] = adopt(std::move(risk.faultedAtTick), {faulted});
    const auto n = static_cast<py::ssize_t>(risk.hops.size());
    py::array_t<double> end(n);
    py::array_t<float> snr(n), periodicity(n), impulsiveness(n), score(n);
    py::array_t<std::uint8_t> state(n), fault(n);
    for (py::ssize_t i = 0; i < n; ++i) {
        const sim::HopCue& h = risk.hops[static_cast<std::size_t>(i)];
        end.mutable_data()[i] = h.endS;
        snr.mutable_data()[i] = h.snrDb;
        periodicity.mutable_data()[i] = h.periodicity;
        impulsiveness.mutable_data()[i] = h.impulsiveness;
        score.mutable_data()[i] = h.score;
        state.mutable_data()[i] = h.state;
        fault.mutable_data()[i] = h.fault;
    }
    py::dict hops;
    hops["end_s"] = end;
    hops["snr_db"] = snr;
    hops["periodicity"] = periodicity;
    hops["impulsiveness"] = impulsiveness;
    hops["score"] = score;
    hops["state"] = state;
    hops["fault"] = fault;
    d["hops"] = hops;
    d["description"] = risk.description;
    d["uses_detector"] = risk.usesDetector;
    d["detector_faults"] = risk.detectorFaults;
    d["sample_rate_hz"] = risk.sampleRateHz;
    return d;
}

[[noreturn]] void raiseFileNotFound(const std::string& message) {
    PyErr_SetString(PyExc_FileNotFoundError, message.c_str());
    throw py::error_already_set();
}

py::dict run(const std::string& path, const std::string& text, const std::string& controllers, long long trials,
             std::uint64_t seed, const std::string& detector, const std::string& audio, const std::string& shard,
             long long jobs, const std::vector<long long>& traced) {
    sim::RunSettings settings;
    settings.controllers = controllers;
    if (trials < 1 || trials > 10000000) raiseValue("trials must be in 1..10000000");
    if (jobs < 0 || jobs > 256) raiseValue("jobs must be in 0..256");
    settings.trials = static_cast<int>(trials);
    settings.seed = seed;
    settings.detector = detector;
    settings.audioFile = audio;
    settings.shard = shard;
    settings.jobs = static_cast<int>(jobs);
    sim::StudyOptions options;
    sim::DetectorKind kind = sim::DetectorKind::Robust;
    std::string error;
    if (!sim::checkRunSettings(settings, sim::SettingNames::Keywords, options, kind, error)) {
        raiseValue(error);
    }
    sim::Scenario scenario;
    if (text.empty()) {
        if (!sim::loadScenario(path, scenario, error)) {
            if (!std::filesystem::exists(path)) raiseFileNotFound(error);
            raiseValue(error);
        }
    } else if (!sim::parseScenario(text, path, scenario, error)) {
        raiseValue(error);
    }
    if (!audio.empty() && !std::filesystem::exists(audio)) {
        raiseFileNotFound(audio + ": audio file not found");
    }

    // One recorder per traced trial of this shard and controller, made before the workers start.
    std::vector<int> slot(static_cast<std::size_t>(options.trials), -1);
    std::vector<int> tracedTrials;
    for (const long long t : traced) {
        if (t < 0 || t >= options.trials) {
            raiseValue("trace: trial " + std::to_string(t) + " is not in 0.." + std::to_string(options.trials - 1));
        }
        if ((t % options.shardCount) != options.shardIndex - 1 || slot[static_cast<std::size_t>(t)] >= 0) continue;
        slot[static_cast<std::size_t>(t)] = static_cast<int>(tracedTrials.size());
        tracedTrials.push_back(static_cast<int>(t));
    }
    const std::size_t nc = options.controllers.size();
    std::vector<int> position(sim::kControllers.size(), -1);
    for (std::size_t c = 0; c < nc; ++c)
        position[static_cast<std::size_t>(options.controllers[c])] = static_cast<int>(c);
    std::vector<std::unique_ptr<TraceRecorder>> recorders;
    for (std::size_t i = 0; i < tracedTrials.size() * nc; ++i) {
        recorders.push_back(std::make_unique<TraceRecorder>(static_cast<int>(scenario.obstacles.size())));
    }
    if (!tracedTrials.empty()) {
        options.telemetryFor = [&](int trial, int controller) -> hal::Telemetry* {
            const int s = slot[static_cast<std::size_t>(trial)];
            if (s < 0) return nullptr;
            return recorders[static_cast<std::size_t>(s) * nc +
                             static_cast<std::size_t>(position[static_cast<std::size_t>(controller)])]
                .get();
        };
    }

    sim::RunOutput out;
    bool ok = false;
    {
        const py::gil_scoped_release release;
        ok = sim::runScenarioStudy(scenario, kind, audio, options, out, error);
    }
    if (!ok) raiseValue(error);

    py::dict d;
    d["json"] = sim::toJson(out.result);
    d["table"] = sim::markdownTables(out.result);
    d["seconds"] = out.seconds;
    d["scenario_name"] = scenario.name;
    py::dict trialsByController;
    py::dict traces;
    for (std::size_t c = 0; c < out.result.controllers.size(); ++c) {
        const sim::ControllerResults& cr = out.result.controllers[c];
        const std::string name(sim::kControllers[static_cast<std::size_t>(cr.controller)].name);
        trialsByController[name.c_str()] = trialArrays(cr.trials);
        py::dict perTrace;
        for (std::size_t i = 0; i < tracedTrials.size(); ++i) {
            py::dict arrays = recorders[i * nc + c]->arrays();
            // The trial's obstacles, perturbed as the study perturbed them.
            const std::vector<sim::ObstacleSpec> field = sim::perturbObstacles(
                scenario, sim::trialSeed(options.seed, static_cast<std::uint64_t>(tracedTrials[i])));
            py::array_t<double> obstacles({static_cast<py::ssize_t>(field.size()), py::ssize_t{4}});
            double* p = obstacles.mutable_data();
            for (const sim::ObstacleSpec& o : field) {
                *p++ = o.center.x;
                *p++ = o.center.y;
                *p++ = o.radiusM;
                *p++ = o.dBaseM;
            }
            arrays["obstacles"] = obstacles;
            perTrace[py::int_(tracedTrials[i])] = arrays;
        }
        traces[name.c_str()] = perTrace;
    }
    d["trials"] = trialsByController;
    d["traces"] = traces;
    d["risk"] = riskArrays(out.risk);
    py::list obstacles;
    for (const sim::ObstacleSpec& o : scenario.obstacles) {
        obstacles.append(py::make_tuple(o.center.x, o.center.y, o.radiusM, o.dBaseM));
    }
    d["obstacles"] = obstacles;
    return d;
}

/// The scenario as the product read it (the parts a plot or an environment needs).
py::dict scenarioDict(const std::string& path, const std::string& text) {
    sim::Scenario s;
    std::string error;
    if (text.empty()) {
        if (!sim::loadScenario(path, s, error)) {
            if (!std::filesystem::exists(path)) raiseFileNotFound(error);
            raiseValue(error);
        }
    } else if (!sim::parseScenario(text, path, s, error)) {
        raiseValue(error);
    }
    py::dict d;
    d["name"] = s.name;
    d["description"] = s.description;
    d["arena"] = py::make_tuple(s.arenaWidthM, s.arenaHeightM);
    py::list walls;
    for (const sim::Wall& w : s.walls) walls.append(py::make_tuple(w.from.x, w.from.y, w.to.x, w.to.y));
    d["walls"] = walls;
    py::list obstacles;
    for (const sim::ObstacleSpec& o : s.obstacles) {
        obstacles.append(py::make_tuple(o.center.x, o.center.y, o.radiusM, o.dBaseM));
    }
    d["obstacles"] = obstacles;
    d["start"] = py::make_tuple(s.startX, s.startY, s.startVMps, s.startThetaRad);
    py::list waypoints;
    for (const sim::Point& p : s.waypoints) waypoints.append(py::make_tuple(p.x, p.y));
    d["waypoints"] = waypoints;
    d["reach_tolerance_m"] = s.reachToleranceM;
    d["time_limit_s"] = s.timeLimitS;
    d["perturbation_factor"] = s.perturbationFactor;
    const sim::ControllerParams& c = s.controller;
    py::dict controller;
    controller["c1"] = c.c1;
    controller["c2"] = c.c2;
    controller["dt_s"] = c.dtS;
    controller["v_des_mps"] = c.vDesMps;
    controller["k1"] = c.k1;
    controller["k2"] = c.k2;
    controller["a_max"] = c.aMax;
    controller["omega_max"] = c.omegaMax;
    controller["aspect"] = c.aspect;
    controller["qp_weight"] = py::make_tuple(c.qpWeightA, c.qpWeightOmega);
    controller["wall_clearance_m"] = c.wallClearanceM;
    d["controller"] = controller;
    py::list on;
    for (const auto& [from, to] : s.audio.onIntervalsS) on.append(py::make_tuple(from, to));
    d["audio_on_s"] = on;
    return d;
}

/// The simulated plant's exact flow (hal::host::unicycleFlow) over dt under a constant u.
py::array_t<double> flow(py::handle state, py::handle u, py::handle dt) {
    const FloatMatrix s(state, "state", 4);
    const FloatMatrix c(u, "u", 2);
    const float t = finiteFloat(dt, "dt");
    if (!(t > 0.0f)) raiseValue("dt must be > 0");
    // The reader narrows to float32 (the filter's type); the plant integrates in double, from
    // the double values given.
    const py::array_t<double, py::array::forcecast> sd = py::array_t<double, py::array::forcecast>::ensure(state);
    const py::array_t<double, py::array::forcecast> ud = py::array_t<double, py::array::forcecast>::ensure(u);
    hal::host::PlantState p{sd.at(0), sd.at(1), sd.at(2), sd.at(3)};
    double c1 = 0.0;
    double s1 = 0.0;
    const hal::host::PlantState next = hal::host::unicycleFlow(p, std::cos(p.theta), std::sin(p.theta), ud.at(0),
                                                               ud.at(1), PyFloat_AsDouble(dt.ptr()), c1, s1);
    py::array_t<double> out(4);
    out.mutable_data()[0] = next.x;
    out.mutable_data()[1] = next.y;
    out.mutable_data()[2] = next.v;
    out.mutable_data()[3] = next.theta;
    return out;
}

}  // namespace

void bindSim(py::module_& m) {
    py::module_ sub = m.def_submodule("sim", "The simulator's study (earshot-sim run)");
    sub.def("run", &run, py::arg("path"), py::arg("text"), py::arg("controllers"), py::arg("trials"), py::arg("seed"),
            py::arg("detector"), py::arg("audio"), py::arg("shard"), py::arg("jobs"), py::arg("trace"),
            "run(path, text, controllers, trials, seed, detector, audio, shard, jobs, trace) -> dict: the "
            "scenario file at path (or, when text is not empty, the TOML text, with path naming it); the "
            "wrapper earshot.sim.run is the documented entry point");
    sub.def("scenario", &scenarioDict, py::arg("path"), py::arg("text"),
            "scenario(path, text) -> dict: a scenario file (or TOML text) as the product reads it");
    sub.def("unicycle_flow", &flow, py::arg("state"), py::arg("u"), py::arg("dt"),
            "unicycle_flow(state, u, dt) -> state after dt under constant u = [a, omega] (the simulated plant's "
            "exact solution, in double precision)");
    py::list names;
    for (const sim::ControllerSpec& c : sim::kControllers) names.append(std::string(c.name));
    sub.attr("CONTROLLERS") = names;
}

}  // namespace earshot_py
