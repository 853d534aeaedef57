// SPDX-License-Identifier: MIT
// earshot-sim run SCENARIO.toml: Monte Carlo over controllers, the paper's table on stdout.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "earshot/audio/detector_config.hpp"
#include "earshot/audio/robust_config.hpp"
#include "sim/commands.hpp"
#include "sim/controllers.hpp"
#include "sim/json.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/rng.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/summary.hpp"
#include "sim/trial.hpp"

namespace sim {
namespace {

int fail(const std::string& message) {
    std::fprintf(stderr, "earshot-sim run: %s\n", message.c_str());
    return 2;
}

bool parseShard(const std::string& text, int& index, int& count) {
    const std::size_t slash = text.find('/');
    if (slash == std::string::npos) {
        return false;
    }
    char* end = nullptr;
    const long k = std::strtol(text.c_str(), &end, 10);
    if (end != text.c_str() + slash) {
        return false;
    }
    const long n = std::strtol(text.c_str() + slash + 1, &end, 10);
    if (*end != '\0' || n < 1 || k < 1 || k > n || n > 1000000) {
        return false;
    }
    index = static_cast<int>(k);
    count = static_cast<int>(n);
    return true;
}

std::string point(const Point& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g]", p.x, p.y);
    return buf;
}

/// Geometry and detector settings for the plot scripts (tools/plots).
std::string geometryJson(const Scenario& s, const StudyOptions& options, DetectorKind detector, bool usesDetector) {
    std::string o = "{\n  \"scenario\": " + json::quote(s.name) + ",\n";
    char buf[1024];
    std::snprintf(buf, sizeof buf, "  \"arena\": [%.17g, %.17g],\n  \"dt_s\": %.17g,\n  \"aspect\": %.17g,\n"
                  "  \"reach_tolerance_m\": %.17g,\n  \"start\": [%.17g, %.17g, %.17g],\n",
                  s.arenaWidthM, s.arenaHeightM, s.controller.dtS, s.controller.aspect, s.reachToleranceM, s.startX,
                  s.startY, s.startThetaRad);
    o += buf;
    o += "  \"walls\": [";
    for (std::size_t i = 0; i < s.walls.size(); ++i) {
        o += (i ? ", " : "") + std::string("[") + point(s.walls[i].from) + ", " + point(s.walls[i].to) + "]";
    }
    o += "],\n  \"waypoints\": [";
    for (std::size_t i = 0; i < s.waypoints.size(); ++i) {
        o += (i ? ", " : "") + point(s.waypoints[i]);
    }
    o += "],\n  \"audio_on_s\": [";
    for (std::size_t i = 0; i < s.audio.onIntervalsS.size(); ++i) {
        o += (i ? ", " : "") + point({s.audio.onIntervalsS[i].first, s.audio.onIntervalsS[i].second});
    }
    o += "],\n";
    if (usesDetector && detector == DetectorKind::Paper) {
        const earshot::audio::DetectorConfig c;
        std::snprintf(buf, sizeof buf,
                      "  \"detector\": {\"name\": \"paper\", \"snr_on_db\": %g, \"snr_off_db\": %g, \"periodicity_on\": %g, "
                      "\"periodicity_off\": %g},\n",
                      static_cast<double>(c.snrOnDb), static_cast<double>(c.snrOffDb), static_cast<double>(c.periodOn),
                      static_cast<double>(c.periodOff));
        o += buf;
    } else if (usesDetector) {
        const earshot::audio::RobustConfig c;
        std::snprintf(buf, sizeof buf,
                      "  \"detector\": {\"name\": \"robust\", \"score_on\": %g, \"score_off\": %g, \"snr_low_db\": %g, "
                      "\"snr_high_db\": %g, \"periodicity_low\": %g, \"periodicity_high\": %g},\n",
                      static_cast<double>(c.scoreOn), static_cast<double>(c.scoreOff), static_cast<double>(c.snrLowDb),
                      static_cast<double>(c.snrHighDb), static_cast<double>(c.periodLow), static_cast<double>(c.periodHigh));
        o += buf;
    } else {
        o += "  \"detector\": null,\n";
    }
    o += "  \"trials\": [";
    bool first = true;
    for (int t = options.shardIndex - 1; t < options.trials; t += options.shardCount) {
        const auto obstacles = perturbObstacles(s, trialSeed(options.seed, static_cast<std::uint64_t>(t)));
        o += first ? "\n" : ",\n";
        first = false;
        o += "    {\"trial\": " + std::to_string(t) + ", \"obstacles\": [";
        for (std::size_t i = 0; i < obstacles.size(); ++i) {
            std::snprintf(buf, sizeof buf, "%s{\"center\": %s, \"radius_m\": %.17g, \"d_base_m\": %.17g}", i ? ", " : "",
                          point(obstacles[i].center).c_str(), obstacles[i].radiusM, obstacles[i].dBaseM);
            o += buf;
        }
        o += "]}";
    }
    o += "\n  ]\n}\n";
    return o;
}

std::string riskCsv(const RiskTimeline& risk, double dtS) {
    std::string o = "t_s,z\n";
    char buf[64];
    for (std::size_t k = 0; k < risk.zAtTick.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%.9g,%.9g\n", static_cast<double>(k) * dtS, static_cast<double>(risk.zAtTick[k]));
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
    std::string controllers = "all";
    int trials = 15;
    std::uint64_t seed = 1;
    std::string detector = "robust";
    std::string audioFile;
    std::string outDir;
    std::string jsonPath;
    bool trace = false;
    std::string shard = "1/1";
    int jobs = 0;
    app.add_option("scenario", scenarioPath, "scenario TOML file")->required();
    app.add_option("--controller", controllers, "nominal|circular|elliptical|all, or a comma list");
    app.add_option("--trials", trials, "trials in the study (default 15)");
    app.add_option("--seed", seed, "study seed; trial t uses a seed derived from (seed, t)");
    app.add_option("--detector", detector, "paper|robust: the detector run over the scenario's audio");
    app.add_option("--audio", audioFile, "audio file replacing the scenario's audio (played from t = 0)");
    app.add_option("--out", outDir, "output directory (geometry.json, risk.csv, hops.csv, table.md, traces)");
    app.add_option("--json", jsonPath, "write the JSON summary here");
    app.add_flag("--trace", trace, "per-step CSV per trial and controller in the --out directory");
    app.add_option("--shard", shard, "K/N: run trials t with t mod N = K-1 (K in 1..N)");
    app.add_option("--jobs", jobs, "worker threads (default: all cores); results do not depend on it");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return fail(e.what());
    }

    StudyOptions options;
    options.trials = trials;
    options.seed = seed;
    options.jobs = jobs;
    std::string error;
    if (trials < 1 || trials > 10000000) {
        return fail("--trials must be in 1..10000000");
    }
    if (jobs < 0 || jobs > 256) {
        return fail("--jobs must be in 0..256");
    }
    if (!parseShard(shard, options.shardIndex, options.shardCount)) {
        return fail("--shard wants K/N with 1 <= K <= N, got '" + shard + "'");
    }
    if (!parseControllers(controllers, options.controllers, error)) {
        return fail("--controller: " + error);
    }
    DetectorKind kind = DetectorKind::Robust;
    if (detector == "paper") {
        kind = DetectorKind::Paper;
    } else if (detector != "robust") {
        return fail("--detector must be paper or robust, got '" + detector + "'");
    }
    if (trace && outDir.empty()) {
        return fail("--trace needs --out DIR");
    }
    Scenario scenario;
    if (!loadScenario(scenarioPath, scenario, error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    if (!audioFile.empty() && !std::filesystem::exists(audioFile)) {
        return fail(audioFile + ": audio file not found");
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

    const auto t0 = std::chrono::steady_clock::now();
    RiskTimeline risk;
    if (!buildRiskTimeline(scenario, kind, tickBudget(scenario), periodUs(scenario), audioFile, risk, error)) {
        return fail(error);
    }
    StudyResult result;
    if (!runStudy(scenario, risk, options, result, error)) {
        return fail(error);
    }
    result.detector = risk.usesDetector ? detectorName(kind) : "none";
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::string table = markdownTables(result);
    if (!jsonPath.empty() && !writeFileAtomic(jsonPath, toJson(result), error)) {
        return fail(error);
    }
    if (!outDir.empty()) {
        const std::string dir = outDir + "/";
        if (!writeFileAtomic(dir + "table.md", table, error) ||
            !writeFileAtomic(dir + "geometry.json", geometryJson(scenario, options, kind, risk.usesDetector), error) ||
            !writeFileAtomic(dir + "risk.csv", riskCsv(risk, scenario.controller.dtS), error) ||
            !writeFileAtomic(dir + "hops.csv", hopsCsv(risk), error)) {
            return fail(error);
        }
    }
    std::fputs(table.c_str(), stdout);
    std::fprintf(stderr, "earshot-sim run: %s, %d trials (shard %d/%d) x %zu controllers in %.3f s; audio: %s\n",
                 scenario.name.c_str(), trials, options.shardIndex, options.shardCount, options.controllers.size(),
                 seconds, risk.description.c_str());
    return 0;
}

}  // namespace sim
