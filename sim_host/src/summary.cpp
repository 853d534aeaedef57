// SPDX-License-Identifier: MIT
#include "sim/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
        s.contacts += t.contacts;
        s.trialsWithContact += t.contacts > 0 ? 1 : 0;
        s.contactDepthMaxM = std::max(s.contactDepthMaxM, t.contactDepthMaxM);
        s.trialsWithViolation += t.violationTimeS > 0.0 ? 1 : 0;
        s.unreachable += t.unreachable ? 1 : 0;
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

json::Json statJson(const Stat& s, bool withRange) {
    const auto orNull = [&](double v) { return s.n ? json::number(v) : json::Json(nullptr); };
    json::Json o;
    o["n"] = s.n;
    o["mean"] = orNull(s.mean);
    o["std"] = orNull(s.std);
    if (withRange) {
        o["min"] = orNull(s.min);
        o["max"] = orNull(s.max);
    }
    return o;
}

}  // namespace

std::string markdownTables(const StudyResult& r) {
    std::string out;
    char head[512];
    std::snprintf(head, sizeof head, "Scenario %s: N = %d trials, seed %llu; mean ± std over successful trials.\n\n",
                  r.scenario.c_str(), r.trials, static_cast<unsigned long long>(r.seed));
    out += head;
    out +=
        "| Method | Path Length [m] | Minimum Signed Distance [m] | Safety Violation Time [s] | Completion Time [s] | "
        "Success Rate |\n";
    out += "|---|---|---|---|---|---|\n";
    std::vector<ControllerSummary> sums;
    for (const auto& c : r.controllers) {
        sums.push_back(summarise(c.trials));
        const ControllerSummary& s = sums.back();
        out += "| " + controllerLabel(c.controller, r.hasAudio) + " | " + pm(s.pathLength, 3) + " | " +
               pm(s.minDistance, 3) + " | " + pm(s.violationTime, 2) + " | " + pm(s.completionTime, 2) + " | " +
               rate(s.success, s.trials) + " |\n";
    }
    out +=
        "\nDistances and violation times against the physical radius. Over all trials (successful or not), "
        "and against the inflated margin r + d_base z(t):\n\n";
    out +=
        "| Method | Min Signed Distance, all [m] | Violation Time, all [s] | Trials with Violation | "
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
    using json::Json;
    using json::number;
    Json o{{"scenario", r.scenario},
           {"trials", r.trials},
           {"seed", r.seed},
           {"audio", r.audio},
           {"detector", r.detector},
           {"has_audio", r.hasAudio},
           {"shard", {{"index", r.shardIndex}, {"count", r.shardCount}}},
           {"std_definition", "population (divide by n)"},
           {"controllers", Json::object()}};
    Json& controllers = o["controllers"];
    for (const auto& c : r.controllers) {
        const ControllerSummary s = summarise(c.trials);
        const ControllerSpec& spec = kControllers[static_cast<std::size_t>(c.controller)];
        Json& j = controllers[std::string(spec.name)];
        j["label"] = controllerLabel(c.controller, r.hasAudio);
        j["trials"] = s.trials;
        j["success"] = s.success;
        j["success_rate"] = number(s.trials ? static_cast<double>(s.success) / s.trials : 0.0);
        j["path_length_m"] = statJson(s.pathLength, false);
        j["min_signed_distance_m"] = statJson(s.minDistance, false);
        j["violation_time_s"] = statJson(s.violationTime, false);
        j["completion_time_s"] = statJson(s.completionTime, false);
        j["min_signed_distance_all_m"] = statJson(s.minDistanceAll, true);
        j["violation_time_all_s"] = statJson(s.violationTimeAll, true);
        j["min_signed_distance_inflated_m"] = statJson(s.minDistanceInflated, false);
        j["min_signed_distance_inflated_all_m"] = statJson(s.minDistanceInflatedAll, true);
        j["violation_time_inflated_all_s"] = statJson(s.violationTimeInflatedAll, true);
        j["trials_with_violation"] = s.trialsWithViolation;
        j["deadlocks"] = s.deadlocks;
        j["deadlocks_recovered"] = s.deadlocksRecovered;
        j["qp_infeasible_steps"] = s.qpInfeasibleSteps;
        j["invalid_input_steps"] = s.invalidInputSteps;
        j["wall_contacts"] = s.wallContacts;
        j["contacts"] = s.contacts;
        j["trials_with_contact"] = s.trialsWithContact;
        j["contact_depth_max_m"] = number(s.contactDepthMaxM);
        j["unreachable"] = s.unreachable;
        Json& per = j["per_trial"] = Json::array();
        for (const TrialMetrics& t : c.trials) {
            per.push_back(Json{{"trial", t.trial},
                               {"seed", t.seed},
                               {"success", t.success},
                               {"deadlock", t.deadlock},
                               {"completion_time_s", number(t.completionTimeS)},
                               {"path_length_m", number(t.pathLengthM)},
                               {"min_signed_distance_m", number(t.minSignedDistanceM)},
                               {"violation_time_s", number(t.violationTimeS)},
                               {"min_signed_distance_inflated_m", number(t.minSignedDistanceInflatedM)},
                               {"violation_time_inflated_s", number(t.violationTimeInflatedS)},
                               {"deadlock_start_s", number(t.deadlockStartS)},
                               {"final_goal_distance_m", number(t.finalGoalDistanceM)},
                               {"waypoints_reached", t.waypointsReached},
                               {"unreachable", t.unreachable},
                               {"unreachable_at_s", number(t.unreachableAtS)},
                               {"waypoints_skipped", t.waypointsSkipped},
                               {"qp_infeasible_steps", t.qpInfeasibleSteps},
                               {"invalid_input_steps", t.invalidInputSteps},
                               {"wall_contacts", t.wallContacts},
                               {"command_lost_ticks", t.commandLostTicks},
                               {"contacts", t.contacts},
                               {"contact_depth_max_m", number(t.contactDepthMaxM)},
                               {"contact_time_s", number(t.contactTimeS)},
                               {"robust_margin_m", number(t.robustMarginM)},
                               {"odometry_lost_ticks", t.odometryLostTicks},
                               {"ticks", t.ticks}});
        }
    }
    return json::text(o);
}

namespace {

using json::Json;

constexpr auto kString = Json::value_t::string;
constexpr auto kNumber = Json::value_t::number_float;  // any number
constexpr auto kUnsigned = Json::value_t::number_unsigned;
constexpr auto kBool = Json::value_t::boolean;
constexpr auto kObject = Json::value_t::object;
constexpr auto kArray = Json::value_t::array;

/// The member `key` of object v if it has type `type` (kNumber: any number), else null with
/// error set.
const Json* member(const Json& v, const char* key, Json::value_t type, const std::string& what, std::string& error) {
    const auto it = v.find(key);
    if (it == v.end() || (type == kNumber ? !it->is_number() : it->type() != type)) {
        error = "missing or mistyped field '" + what + "'";
        return nullptr;
    }
    return &*it;
}

/// A per-trial field: a number, or null for a metric that does not apply (NaN).
bool trialNumber(const Json& record, const char* key, double& dst, std::string& error) {
    const auto it = record.find(key);
    if (it == record.end() || !(it->is_number() || it->is_null())) {
        error = std::string("per_trial record without '") + key + "'";
        return false;
    }
    dst = it->is_null() ? std::nan("") : it->get<double>();
    return true;
}

bool trialBool(const Json& record, const char* key, bool& dst, std::string& error) {
    const auto it = record.find(key);
    if (it == record.end() || !it->is_boolean()) {
        error = std::string("per_trial record without '") + key + "'";
        return false;
    }
    dst = it->get<bool>();
    return true;
}

bool readTrial(const Json& item, TrialMetrics& t, std::string& error) {
    double trial = 0, waypoints = 0, qp = 0, invalid = 0, walls = 0, ticks = 0, skipped = 0;
    if (!trialNumber(item, "trial", trial, error) || !trialBool(item, "success", t.success, error) ||
        !trialBool(item, "deadlock", t.deadlock, error) ||
        !trialNumber(item, "completion_time_s", t.completionTimeS, error) ||
        !trialNumber(item, "path_length_m", t.pathLengthM, error) ||
        !trialNumber(item, "min_signed_distance_m", t.minSignedDistanceM, error) ||
        !trialNumber(item, "violation_time_s", t.violationTimeS, error) ||
        !trialNumber(item, "min_signed_distance_inflated_m", t.minSignedDistanceInflatedM, error) ||
        !trialNumber(item, "violation_time_inflated_s", t.violationTimeInflatedS, error) ||
        !trialNumber(item, "deadlock_start_s", t.deadlockStartS, error) ||
        !trialNumber(item, "final_goal_distance_m", t.finalGoalDistanceM, error) ||
        !trialNumber(item, "waypoints_reached", waypoints, error) ||
        !trialNumber(item, "qp_infeasible_steps", qp, error) ||
        !trialNumber(item, "invalid_input_steps", invalid, error) ||
        !trialNumber(item, "wall_contacts", walls, error) || !trialNumber(item, "ticks", ticks, error) ||
        !trialBool(item, "unreachable", t.unreachable, error) ||
        !trialNumber(item, "unreachable_at_s", t.unreachableAtS, error) ||
        !trialNumber(item, "waypoints_skipped", skipped, error)) {
        return false;
    }
    const Json* seed = member(item, "seed", kUnsigned, "seed", error);
    if (seed == nullptr) {
        return false;
    }
    t.seed = seed->get<std::uint64_t>();
    t.trial = static_cast<int>(trial);
    t.waypointsReached = static_cast<int>(waypoints);
    t.qpInfeasibleSteps = static_cast<std::uint32_t>(qp);
    t.invalidInputSteps = static_cast<std::uint32_t>(invalid);
    t.wallContacts = static_cast<std::uint32_t>(walls);
    t.ticks = static_cast<std::uint32_t>(ticks);
    t.waypointsSkipped = static_cast<int>(skipped);
    // Optional: 0 when absent (a record of a trial without an external command source).
    if (const auto c = item.find("contacts"); c != item.end() && c->is_number_unsigned()) {
        t.contacts = c->get<std::uint32_t>();
    }
    if (const auto c = item.find("odometry_lost_ticks"); c != item.end() && c->is_number_unsigned()) {
        t.odometryLostTicks = c->get<std::uint32_t>();
    }
    for (const auto& [key, field] : {std::pair<const char*, double*>{"contact_depth_max_m", &t.contactDepthMaxM},
                                     {"contact_time_s", &t.contactTimeS},
                                     {"robust_margin_m", &t.robustMarginM}}) {
        if (const auto c = item.find(key); c != item.end() && c->is_number()) {
            *field = c->get<double>();
        }
    }
    if (const auto lost = item.find("command_lost_ticks"); lost != item.end() && lost->is_number_unsigned()) {
        t.commandLostTicks = lost->get<std::uint32_t>();
    }
    return true;
}

}  // namespace

bool fromJson(const std::string& text, StudyResult& out, std::string& error) {
    Json root;
    if (!json::parse(text, root, error)) {
        return false;
    }
    out = StudyResult{};
    if (!root.is_object()) {
        error = "the document is not a JSON object";
        return false;
    }
    const Json* v = nullptr;
    if ((v = member(root, "scenario", kString, "scenario", error)) == nullptr) return false;
    out.scenario = v->get<std::string>();
    if ((v = member(root, "trials", kNumber, "trials", error)) == nullptr) return false;
    out.trials = v->get<int>();
    if ((v = member(root, "seed", kUnsigned, "seed", error)) == nullptr) return false;
    out.seed = v->get<std::uint64_t>();
    if ((v = member(root, "audio", kString, "audio", error)) == nullptr) return false;
    out.audio = v->get<std::string>();
    if ((v = member(root, "detector", kString, "detector", error)) == nullptr) return false;
    out.detector = v->get<std::string>();
    if ((v = member(root, "has_audio", kBool, "has_audio", error)) == nullptr) return false;
    out.hasAudio = v->get<bool>();
    const Json* shard = member(root, "shard", kObject, "shard", error);
    if (shard == nullptr) return false;
    if ((v = member(*shard, "index", kNumber, "shard.index", error)) == nullptr) return false;
    out.shardIndex = v->get<int>();
    if ((v = member(*shard, "count", kNumber, "shard.count", error)) == nullptr) return false;
    out.shardCount = v->get<int>();
    const Json* controllers = member(root, "controllers", kObject, "controllers", error);
    if (controllers == nullptr) return false;
    for (const auto& [name, body] : controllers->items()) {
        ControllerResults cr;
        cr.controller = findController(name);
        if (cr.controller < 0) {
            error = "unknown controller '" + name + "'";
            return false;
        }
        const Json* per = member(body, "per_trial", kArray, "controllers." + name + ".per_trial", error);
        if (per == nullptr) {
            return false;
        }
        for (const Json& item : *per) {
            TrialMetrics t;
            if (!item.is_object()) {
                error = "controllers." + name + ".per_trial holds a record that is not an object";
                return false;
            }
            if (!readTrial(item, t, error)) {
                return false;
            }
            cr.trials.push_back(t);
        }
        out.controllers.push_back(std::move(cr));
    }
    return true;
}

}  // namespace sim
