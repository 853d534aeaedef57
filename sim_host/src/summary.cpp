// SPDX-License-Identifier: MIT
#include "sim/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sim/controllers.hpp"
#include "sim/json.hpp"

namespace sim {

Stat statOf(const std::vector<double>& values) {
    Stat s;
    s.n = static_cast<int>(values.size());
    if (values.empty()) {
        return s;
    }
    double sum = 0.0;
    s.min = values.front();
    s.max = values.front();
    for (const double v : values) {
        sum += v;
        s.min = std::min(s.min, v);
        s.max = std::max(s.max, v);
    }
    s.mean = sum / s.n;
    double ss = 0.0;
    for (const double v : values) {
        ss += (v - s.mean) * (v - s.mean);
    }
    s.std = std::sqrt(ss / s.n);
    return s;
}

ControllerSummary summarise(const std::vector<TrialMetrics>& trials) {
    ControllerSummary s;
    s.trials = static_cast<int>(trials.size());
    std::vector<double> path, dist, viol, comp, distAll, violAll, inflAll, inflViolAll, infl;
    for (const auto& t : trials) {
        distAll.push_back(t.minSignedDistanceM);
        violAll.push_back(t.violationTimeS);
        inflAll.push_back(t.minSignedDistanceInflatedM);
        inflViolAll.push_back(t.violationTimeInflatedS);
        s.deadlocks += t.deadlock ? 1 : 0;
        s.deadlocksRecovered += t.deadlock && t.success ? 1 : 0;
        s.qpInfeasibleSteps += t.qpInfeasibleSteps;
        s.invalidInputSteps += t.invalidInputSteps;
        s.wallContacts += t.wallContacts;
        s.trialsWithViolation += t.violationTimeS > 0.0 ? 1 : 0;
        if (t.success) {
            ++s.success;
            path.push_back(t.pathLengthM);
            dist.push_back(t.minSignedDistanceM);
            viol.push_back(t.violationTimeS);
            comp.push_back(t.completionTimeS);
            infl.push_back(t.minSignedDistanceInflatedM);
        }
    }
    s.pathLength = statOf(path);
    s.minDistance = statOf(dist);
    s.violationTime = statOf(viol);
    s.completionTime = statOf(comp);
    s.minDistanceAll = statOf(distAll);
    s.violationTimeAll = statOf(violAll);
    s.minDistanceInflatedAll = statOf(inflAll);
    s.violationTimeInflatedAll = statOf(inflViolAll);
    s.minDistanceInflated = statOf(infl);
    return s;
}

namespace {

std::string pm(const Stat& s, int decimals) {
    if (s.n == 0) {
        return "n/a";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f ± %.*f", decimals, s.mean, decimals, s.std);
    return buf;
}

std::string rate(int success, int trials) {
    char buf[64];
    const double pct = trials > 0 ? 100.0 * success / trials : 0.0;
    if (std::fabs(pct - std::round(pct)) < 1e-9) {
        std::snprintf(buf, sizeof buf, "%d/%d (%.0f%%)", success, trials, pct);
    } else {
        std::snprintf(buf, sizeof buf, "%d/%d (%.1f%%)", success, trials, pct);
    }
    return buf;
}

std::string num(double v) {
    if (!std::isfinite(v)) {
        return "null";
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string statJson(const Stat& s, bool withRange) {
    std::string out = "{\"n\": " + std::to_string(s.n) + ", \"mean\": " + (s.n ? num(s.mean) : "null") +
                      ", \"std\": " + (s.n ? num(s.std) : "null");
    if (withRange) {
        out += ", \"min\": " + (s.n ? num(s.min) : "null") + ", \"max\": " + (s.n ? num(s.max) : "null");
    }
    return out + "}";
}

}  // namespace

std::string markdownTables(const StudyResult& r) {
    std::string out;
    char head[512];
    std::snprintf(head, sizeof head, "Scenario %s: N = %d trials, seed %llu; mean ± std over successful trials.\n\n",
                  r.scenario.c_str(), r.trials, static_cast<unsigned long long>(r.seed));
    out += head;
    out += "| Method | Path Length [m] | Minimum Signed Distance [m] | Safety Violation Time [s] | Completion Time [s] | Success Rate |\n";
    out += "|---|---|---|---|---|---|\n";
    std::vector<ControllerSummary> sums;
    for (const auto& c : r.controllers) {
        sums.push_back(summarise(c.trials));
        const ControllerSummary& s = sums.back();
        out += "| " + controllerLabel(c.controller, r.hasAudio) + " | " + pm(s.pathLength, 3) + " | " +
               pm(s.minDistance, 3) + " | " + pm(s.violationTime, 2) + " | " + pm(s.completionTime, 2) + " | " +
               rate(s.success, s.trials) + " |\n";
    }
    out += "\nDistances and violation times against the physical radius. Over all trials (successful or not), "
           "and against the inflated margin r + d_base z(t):\n\n";
    out += "| Method | Min Signed Distance, all [m] | Violation Time, all [s] | Trials with Violation | "
           "Min Signed Distance to Inflated Margin, all [m] | Inflated-Margin Violation Time, all [s] | Deadlocks | "
           "QP-Infeasible Steps | Wall Contacts |\n";
    out += "|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
        const ControllerSummary& s = sums[i];
        char row[512];
        std::snprintf(row, sizeof row, "| %s | %s (min %.3f) | %s | %d | %s (min %.3f) | %s | %d | %lld | %lld |\n",
                      controllerLabel(r.controllers[i].controller, r.hasAudio).c_str(), pm(s.minDistanceAll, 3).c_str(),
                      s.minDistanceAll.min, pm(s.violationTimeAll, 2).c_str(), s.trialsWithViolation,
                      pm(s.minDistanceInflatedAll, 3).c_str(), s.minDistanceInflatedAll.min,
                      pm(s.violationTimeInflatedAll, 2).c_str(), s.deadlocks, s.qpInfeasibleSteps, s.wallContacts);
        out += row;
    }
    return out;
}

std::string toJson(const StudyResult& r) {
    std::string o = "{\n";
    o += "  \"scenario\": " + json::quote(r.scenario) + ",\n";
    o += "  \"trials\": " + std::to_string(r.trials) + ",\n";
    o += "  \"seed\": " + std::to_string(r.seed) + ",\n";
    o += "  \"audio\": " + json::quote(r.audio) + ",\n";
    o += "  \"detector\": " + json::quote(r.detector) + ",\n";
    o += "  \"has_audio\": " + std::string(r.hasAudio ? "true" : "false") + ",\n";
    o += "  \"shard\": {\"index\": " + std::to_string(r.shardIndex) + ", \"count\": " + std::to_string(r.shardCount) + "},\n";
    o += "  \"std_definition\": \"population (divide by n)\",\n";
    o += "  \"controllers\": {";
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
        const auto& c = r.controllers[i];
        const ControllerSummary s = summarise(c.trials);
        const ControllerSpec& spec = kControllers[static_cast<std::size_t>(c.controller)];
        o += i == 0 ? "\n" : ",\n";
        o += "    " + json::quote(std::string(spec.name)) + ": {\n";
        o += "      \"label\": " + json::quote(controllerLabel(c.controller, r.hasAudio)) + ",\n";
        o += "      \"trials\": " + std::to_string(s.trials) + ",\n";
        o += "      \"success\": " + std::to_string(s.success) + ",\n";
        o += "      \"success_rate\": " + num(s.trials ? static_cast<double>(s.success) / s.trials : 0.0) + ",\n";
        o += "      \"path_length_m\": " + statJson(s.pathLength, false) + ",\n";
        o += "      \"min_signed_distance_m\": " + statJson(s.minDistance, false) + ",\n";
        o += "      \"violation_time_s\": " + statJson(s.violationTime, false) + ",\n";
        o += "      \"completion_time_s\": " + statJson(s.completionTime, false) + ",\n";
        o += "      \"min_signed_distance_all_m\": " + statJson(s.minDistanceAll, true) + ",\n";
        o += "      \"violation_time_all_s\": " + statJson(s.violationTimeAll, true) + ",\n";
        o += "      \"min_signed_distance_inflated_m\": " + statJson(s.minDistanceInflated, false) + ",\n";
        o += "      \"min_signed_distance_inflated_all_m\": " + statJson(s.minDistanceInflatedAll, true) + ",\n";
        o += "      \"violation_time_inflated_all_s\": " + statJson(s.violationTimeInflatedAll, true) + ",\n";
        o += "      \"trials_with_violation\": " + std::to_string(s.trialsWithViolation) + ",\n";
        o += "      \"deadlocks\": " + std::to_string(s.deadlocks) + ",\n";
        o += "      \"deadlocks_recovered\": " + std::to_string(s.deadlocksRecovered) + ",\n";
        o += "      \"qp_infeasible_steps\": " + std::to_string(s.qpInfeasibleSteps) + ",\n";
        o += "      \"invalid_input_steps\": " + std::to_string(s.invalidInputSteps) + ",\n";
        o += "      \"wall_contacts\": " + std::to_string(s.wallContacts) + ",\n";
        o += "      \"per_trial\": [";
        for (std::size_t k = 0; k < c.trials.size(); ++k) {
            const TrialMetrics& t = c.trials[k];
            o += k == 0 ? "\n" : ",\n";
            o += "        {\"trial\": " + std::to_string(t.trial) + ", \"seed\": " + std::to_string(t.seed) +
                 ", \"success\": " + (t.success ? "true" : "false") + ", \"deadlock\": " + (t.deadlock ? "true" : "false") +
                 ", \"completion_time_s\": " + num(t.completionTimeS) + ", \"path_length_m\": " + num(t.pathLengthM) +
                 ", \"min_signed_distance_m\": " + num(t.minSignedDistanceM) +
                 ", \"violation_time_s\": " + num(t.violationTimeS) +
                 ", \"min_signed_distance_inflated_m\": " + num(t.minSignedDistanceInflatedM) +
                 ", \"violation_time_inflated_s\": " + num(t.violationTimeInflatedS) +
                 ", \"deadlock_start_s\": " + num(t.deadlockStartS) +
                 ", \"final_goal_distance_m\": " + num(t.finalGoalDistanceM) +
                 ", \"waypoints_reached\": " + std::to_string(t.waypointsReached) +
                 ", \"qp_infeasible_steps\": " + std::to_string(t.qpInfeasibleSteps) +
                 ", \"invalid_input_steps\": " + std::to_string(t.invalidInputSteps) +
                 ", \"wall_contacts\": " + std::to_string(t.wallContacts) + ", \"ticks\": " + std::to_string(t.ticks) + "}";
        }
        o += c.trials.empty() ? "]\n" : "\n      ]\n";
        o += "    }";
    }
    o += "\n  }\n}\n";
    return o;
}

namespace {

bool need(const json::Value* v, json::Value::Type type, const std::string& what, std::string& error) {
    if (v == nullptr || v->type != type) {
        error = "missing or mistyped field '" + what + "'";
        return false;
    }
    return true;
}

}  // namespace

bool fromJson(const std::string& text, StudyResult& out, std::string& error) {
    using T = json::Value::Type;
    json::Value root;
    if (!json::parse(text, root, error)) {
        return false;
    }
    out = StudyResult{};
    const json::Value* v = nullptr;
    if (!need(v = root.find("scenario"), T::String, "scenario", error)) return false;
    out.scenario = v->text;
    if (!need(v = root.find("trials"), T::Number, "trials", error)) return false;
    out.trials = std::atoi(v->text.c_str());
    if (!need(v = root.find("seed"), T::Number, "seed", error)) return false;
    out.seed = std::strtoull(v->text.c_str(), nullptr, 10);
    if (!need(v = root.find("audio"), T::String, "audio", error)) return false;
    out.audio = v->text;
    if (!need(v = root.find("detector"), T::String, "detector", error)) return false;
    out.detector = v->text;
    if (!need(v = root.find("has_audio"), T::Bool, "has_audio", error)) return false;
    out.hasAudio = v->boolean;
    const json::Value* shard = root.find("shard");
    if (!need(shard, T::Object, "shard", error)) return false;
    if (!need(v = shard->find("index"), T::Number, "shard.index", error)) return false;
    out.shardIndex = std::atoi(v->text.c_str());
    if (!need(v = shard->find("count"), T::Number, "shard.count", error)) return false;
    out.shardCount = std::atoi(v->text.c_str());
    const json::Value* controllers = root.find("controllers");
    if (!need(controllers, T::Object, "controllers", error)) return false;
    for (std::size_t member = 0; member < controllers->keys.size(); ++member) {
        const std::string& name = controllers->keys[member];
        const json::Value& body = controllers->items[member];
        ControllerResults cr;
        cr.controller = findController(name);
        if (cr.controller < 0) {
            error = "unknown controller '" + name + "'";
            return false;
        }
        const json::Value* per = body.find("per_trial");
        if (!need(per, T::Array, "controllers." + name + ".per_trial", error)) return false;
        for (const auto& item : per->items) {
            TrialMetrics t;
            auto numField = [&](const char* key, double& dst) {
                const json::Value* f = item.find(key);
                if (f == nullptr || (f->type != T::Number && f->type != T::Null)) {
                    error = std::string("per_trial record without '") + key + "'";
                    return false;
                }
                dst = f->type == T::Null ? std::nan("") : f->number();
                return true;
            };
            auto boolField = [&](const char* key, bool& dst) {
                const json::Value* f = item.find(key);
                if (f == nullptr || f->type != T::Bool) {
                    error = std::string("per_trial record without '") + key + "'";
                    return false;
                }
                dst = f->boolean;
                return true;
            };
            double trial = 0, waypoints = 0, qp = 0, invalid = 0, walls = 0, ticks = 0;
            if (!numField("trial", trial) || !boolField("success", t.success) || !boolField("deadlock", t.deadlock) ||
                !numField("completion_time_s", t.completionTimeS) || !numField("path_length_m", t.pathLengthM) ||
                !numField("min_signed_distance_m", t.minSignedDistanceM) || !numField("violation_time_s", t.violationTimeS) ||
                !numField("min_signed_distance_inflated_m", t.minSignedDistanceInflatedM) ||
                !numField("violation_time_inflated_s", t.violationTimeInflatedS) ||
                !numField("deadlock_start_s", t.deadlockStartS) || !numField("final_goal_distance_m", t.finalGoalDistanceM) ||
                !numField("waypoints_reached", waypoints) || !numField("qp_infeasible_steps", qp) ||
                !numField("invalid_input_steps", invalid) || !numField("wall_contacts", walls) || !numField("ticks", ticks)) {
                return false;
            }
            const json::Value* seed = item.find("seed");
            if (!need(seed, T::Number, "seed", error)) return false;
            t.seed = std::strtoull(seed->text.c_str(), nullptr, 10);
            t.trial = static_cast<int>(trial);
            t.waypointsReached = static_cast<int>(waypoints);
            t.qpInfeasibleSteps = static_cast<std::uint32_t>(qp);
            t.invalidInputSteps = static_cast<std::uint32_t>(invalid);
            t.wallContacts = static_cast<std::uint32_t>(walls);
            t.ticks = static_cast<std::uint32_t>(ticks);
            cr.trials.push_back(t);
        }
        out.controllers.push_back(std::move(cr));
    }
    return true;
}

bool writeFileAtomic(const std::string& path, const std::string& text, std::string& error) {
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) {
        error = path + ": cannot create file";
        return false;
    }
    const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const bool closed = std::fclose(f) == 0;
    if (!wrote || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        error = path + ": write failed";
        return false;
    }
    return true;
}

}  // namespace sim
