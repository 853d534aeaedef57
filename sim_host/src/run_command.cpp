// SPDX-License-Identifier: MIT
// earshot-sim run SCENARIO.toml: Monte Carlo over controllers, the paper's table on stdout.
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "earshot/audio/detector_config.hpp"
#include "earshot/audio/robust_config.hpp"
#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/commands.hpp"
#include "sim/controllers.hpp"
#include "sim/json.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/rng.hpp"
#include "sim/run_study.hpp"
#include "sim/scenario.hpp"
#include "sim/summary.hpp"
#include "sim/trial.hpp"

namespace sim {
namespace {

int fail(const std::string& message) { return commandFailure("earshot-sim run", message); }

json::Json point(const Point& p) { return json::Json::array({p.x, p.y}); }

/// A detector threshold as the geometry file gives it: six significant digits.
json::Json threshold(float v) { return json::rounded(static_cast<double>(v), 6); }

/// Geometry and detector settings for the plot scripts (tools/plots).
std::string geometryJson(const Scenario& s, const StudyOptions& options, DetectorKind detector, bool usesDetector) {
    using json::Json;
    Json o;
    o["scenario"] = s.name;
    o["arena"] = Json::array({s.arenaWidthM, s.arenaHeightM});
    o["dt_s"] = s.controller.dtS;
    o["aspect"] = s.controller.aspect;
    o["reach_tolerance_m"] = s.reachToleranceM;
    o["start"] = Json::array({s.startX, s.startY, s.startThetaRad});
    Json& walls = o["walls"] = Json::array();
    for (const auto& w : s.walls) {
        walls.push_back(Json::array({point(w.from), point(w.to)}));
    }
    Json& waypoints = o["waypoints"] = Json::array();
    for (const Point& p : s.waypoints) {
        waypoints.push_back(point(p));
    }
    Json& audioOn = o["audio_on_s"] = Json::array();
    for (const auto& [from, to] : s.audio.onIntervalsS) {
        audioOn.push_back(Json::array({from, to}));
    }
    if (usesDetector && detector == DetectorKind::Paper) {
        const earshot::audio::DetectorConfig c;
        o["detector"] = Json{{"name", "paper"},
                             {"snr_on_db", threshold(c.snrOnDb)},
                             {"snr_off_db", threshold(c.snrOffDb)},
                             {"periodicity_on", threshold(c.periodOn)},
                             {"periodicity_off", threshold(c.periodOff)}};
    } else if (usesDetector) {
        const earshot::audio::RobustConfig c;
        o["detector"] = Json{{"name", "robust"},
                             {"score_on", threshold(c.scoreOn)},
                             {"score_off", threshold(c.scoreOff)},
                             {"snr_low_db", threshold(c.snrLowDb)},
                             {"snr_high_db", threshold(c.snrHighDb)},
                             {"periodicity_low", threshold(c.periodLow)},
                             {"periodicity_high", threshold(c.periodHigh)}};
    } else {
        o["detector"] = nullptr;
    }
    Json& trials = o["trials"] = Json::array();
    for (int t = options.shardIndex - 1; t < options.trials; t += options.shardCount) {
        Json obstacles = Json::array();
        for (const ObstacleSpec& ob : perturbObstacles(s, trialSeed(options.seed, static_cast<std::uint64_t>(t)))) {
            obstacles.push_back(Json{{"center", point(ob.center)}, {"radius_m", ob.radiusM}, {"d_base_m", ob.dBaseM}});
        }
        trials.push_back(Json{{"trial", t}, {"obstacles", std::move(obstacles)}});
    }
    return json::text(o);
}

std::string riskCsv(const RiskTimeline& risk, double dtS) {
    std::string o = "t_s,z\n";
    char buf[64];
    for (std::size_t k = 0; k < risk.zAtTick.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%.9g,%.9g\n", static_cast<double>(k) * dtS,
                      static_cast<double>(risk.zAtTick[k]));
        o += buf;
    }
    return o;
}

std::string hopsCsv(const RiskTimeline& risk) {
    std::string o = "end_s,snr_db,periodicity,impulsiveness,score,state,fault\n";
    char buf[160];
    for (const HopCue& h : risk.hops) {
        std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%u,%u\n", h.endS, static_cast<double>(h.snrDb),
                      static_cast<double>(h.periodicity), static_cast<double>(h.impulsiveness),
                      static_cast<double>(h.score), static_cast<unsigned>(h.state), static_cast<unsigned>(h.fault));
        o += buf;
    }
    return o;
}

}  // namespace

int runCommand(int argc, char** argv) {
    CLI::App app{"Run a scenario: Monte Carlo over controllers; prints the paper's table."};
    app.name("earshot-sim run");
    std::string scenarioPath;
    RunSettings settings;
    std::string outDir;
    std::string jsonPath;
    bool trace = false;
    app.add_option("scenario", scenarioPath, "scenario TOML file")->required();
    app.add_option("--controller", settings.controllers, "nominal|circular|elliptical|all, or a comma list");
    app.add_option("--trials", settings.trials, "trials in the study (default 15)");
    app.add_option("--seed", settings.seed, "study seed; trial t uses a seed derived from (seed, t)");
    app.add_option("--detector", settings.detector, "paper|robust: the detector run over the scenario's audio");
    app.add_option("--audio", settings.audioFile, "audio file replacing the scenario's audio (played from t = 0)");
    app.add_option("--out", outDir, "output directory (geometry.json, risk.csv, hops.csv, table.md, traces)");
    app.add_option("--json", jsonPath, "write the JSON summary here");
    app.add_flag("--trace", trace, "per-step CSV per trial and controller in the --out directory");
    app.add_option("--shard", settings.shard, "K/N: run trials t with t mod N = K-1 (K in 1..N)");
    app.add_option("--jobs", settings.jobs, "worker threads (default: all cores); results do not depend on it");
    if (const auto exit = parseCommandLine(app, argc, argv)) {
        return *exit;
    }

    StudyOptions options;
    DetectorKind kind = DetectorKind::Robust;
    std::string error;
    if (!checkRunSettings(settings, SettingNames::Flags, options, kind, error)) {
        return fail(error);
    }
    if (trace && outDir.empty()) {
        return fail("--trace needs --out DIR");
    }
    Scenario scenario;
    if (!loadScenario(scenarioPath, scenario, error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    if (!settings.audioFile.empty() && !std::filesystem::exists(settings.audioFile)) {
        return fail(settings.audioFile + ": audio file not found");
    }
    if (!outDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(outDir, ec);
        if (ec || !std::filesystem::is_directory(outDir)) {
            return fail(outDir + ": cannot create output directory");
        }
        if (trace) {
            options.traceDir = outDir;
        }
    }

    RunOutput run;
    if (!runScenarioStudy(scenario, kind, settings.audioFile, options, run, error)) {
        return fail(error);
    }
    const RiskTimeline& risk = run.risk;
    const StudyResult& result = run.result;
    const double seconds = run.seconds;

    const std::string table = markdownTables(result);
    if (!jsonPath.empty() && !hal::host::writeFileAtomic(jsonPath, toJson(result), error)) {
        return fail(error);
    }
    if (!outDir.empty()) {
        const std::string dir = outDir + "/";
        if (!hal::host::writeFileAtomic(dir + "table.md", table, error) ||
            !hal::host::writeFileAtomic(dir + "geometry.json", geometryJson(scenario, options, kind, risk.usesDetector),
                                        error) ||
            !hal::host::writeFileAtomic(dir + "risk.csv", riskCsv(risk, scenario.controller.dtS), error) ||
            !hal::host::writeFileAtomic(dir + "hops.csv", hopsCsv(risk), error)) {
            return fail(error);
        }
    }
    std::fputs(table.c_str(), stdout);
    std::fprintf(stderr, "earshot-sim run: %s, %d trials (shard %d/%d) x %zu controllers in %.3f s; audio: %s\n",
                 scenario.name.c_str(), settings.trials, options.shardIndex, options.shardCount,
                 options.controllers.size(), seconds, risk.description.c_str());
    return 0;
}

}  // namespace sim
