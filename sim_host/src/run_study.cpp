// SPDX-License-Identifier: MIT
#include "sim/run_study.hpp"

#include <chrono>
#include <cstdlib>

#include "sim/controllers.hpp"
#include "sim/trial.hpp"

namespace sim {
namespace {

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

}  // namespace

bool checkRunSettings(const RunSettings& settings, SettingNames names, StudyOptions& options, DetectorKind& detector,
                      std::string& error) {
    const auto name = [&](const char* flag, const char* keyword) {
        return std::string(names == SettingNames::Flags ? flag : keyword);
    };
    options.trials = settings.trials;
    options.seed = settings.seed;
    options.jobs = settings.jobs;
    if (settings.trials < 1 || settings.trials > 10000000) {
        error = name("--trials", "trials") + " must be in 1..10000000";
        return false;
    }
    if (settings.jobs < 0 || settings.jobs > 256) {
        error = name("--jobs", "jobs") + " must be in 0..256";
        return false;
    }
    if (!parseShard(settings.shard, options.shardIndex, options.shardCount)) {
        error = name("--shard", "shard") + " wants K/N with 1 <= K <= N, got '" + settings.shard + "'";
        return false;
    }
    if (!parseControllers(settings.controllers, options.controllers, error)) {
        error = name("--controller", "controllers") + ": " + error;
        return false;
    }
    detector = DetectorKind::Robust;
    if (settings.detector == "paper") {
        detector = DetectorKind::Paper;
    } else if (settings.detector != "robust") {
        error = name("--detector", "detector") + " must be paper or robust, got '" + settings.detector + "'";
        return false;
    }
    return true;
}

bool runScenarioStudy(const Scenario& scenario, DetectorKind detector, const std::string& audioFile,
                      const StudyOptions& options, RunOutput& out, std::string& error) {
    const auto t0 = std::chrono::steady_clock::now();
    out.risk = RiskTimeline{};
    if (!buildRiskTimeline(scenario, detector, tickBudget(scenario), periodUs(scenario), audioFile, out.risk, error)) {
        return false;
    }
    if (!runStudy(scenario, out.risk, options, out.result, error)) {
        return false;
    }
    out.result.detector = out.risk.usesDetector ? detectorName(detector) : "none";
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return true;
}

}  // namespace sim
