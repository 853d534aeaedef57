// SPDX-License-Identifier: MIT
// bench_sim [--trials N] [--jobs J] [--scenario FILE] [--detector paper|robust]
// Times a Monte Carlo study (default: 1000 trials of paper-s2 with nominal, circular and
// elliptical) end to end: scenario load, audio analysis (once per run), trials, summary.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/summary.hpp"
#include "sim/trial.hpp"

int main(int argc, char** argv) {
    int trials = 1000;
    int jobs = 0;
    std::string scenarioPath = std::string(EARSHOT_SCENARIO_DIR) + "/paper-s2.toml";
    sim::DetectorKind detector = sim::DetectorKind::Robust;
    for (int i = 1; i < argc; ++i) {
        const bool hasValue = i + 1 < argc;
        if (std::strcmp(argv[i], "--trials") == 0 && hasValue) {
            trials = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--jobs") == 0 && hasValue) {
            jobs = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--scenario") == 0 && hasValue) {
            scenarioPath = argv[++i];
        } else if (std::strcmp(argv[i], "--detector") == 0 && hasValue) {
            detector = std::strcmp(argv[++i], "paper") == 0 ? sim::DetectorKind::Paper : sim::DetectorKind::Robust;
        } else {
            std::fprintf(stderr, "bench_sim: unknown argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (trials < 1) {
        std::fprintf(stderr, "bench_sim: --trials must be >= 1\n");
        return 2;
    }
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    sim::Scenario scenario;
    std::string error;
    if (!sim::loadScenario(scenarioPath, scenario, error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    sim::RiskTimeline risk;
    if (!sim::buildRiskTimeline(scenario, detector, sim::tickBudget(scenario), sim::periodUs(scenario), "", risk,
                                error)) {
        std::fprintf(stderr, "bench_sim: %s\n", error.c_str());
        return 2;
    }
    const auto t1 = Clock::now();
    sim::StudyOptions options;
    options.trials = trials;
    options.seed = 1;
    options.jobs = jobs;
    options.controllers = {0, 1, 2};
    sim::StudyResult result;
    if (!sim::runStudy(scenario, risk, options, result, error)) {
        std::fprintf(stderr, "bench_sim: %s\n", error.c_str());
        return 2;
    }
    const std::string table = sim::markdownTables(result);
    const auto t2 = Clock::now();

    long long ticks = 0;
    unsigned maxExec = 0;
    double execSum = 0.0;
    for (const auto& c : result.controllers) {
        for (const auto& t : c.trials) {
            ticks += t.ticks;
            maxExec = t.execMaxUs > maxExec ? t.execMaxUs : maxExec;
            execSum += t.execMeanUs * t.ticks;
        }
    }
    const double setupS = std::chrono::duration<double>(t1 - t0).count();
    const double studyS = std::chrono::duration<double>(t2 - t1).count();
    const unsigned threads = jobs > 0 ? static_cast<unsigned>(jobs) : std::thread::hardware_concurrency();
    std::printf("bench_sim: %s, %d trials x 3 controllers, %u threads, detector %s\n", scenario.name.c_str(), trials,
                threads, sim::detectorName(detector));
    std::printf("  scenario + audio analysis (once per run): %.3f s (%zu samples)\n", setupS, risk.samples.size());
    std::printf("  trials + summary:                         %.3f s\n", studyS);
    std::printf("  total:                                    %.3f s  (target <= 5 s for 1000 trials, Release)\n",
                setupS + studyS);
    std::printf(
        "  %lld control ticks, %.2f us per tick (wall, all threads), ControlLoop::tick mean %.2f us, max %u us\n",
        ticks, 1e6 * studyS * threads / static_cast<double>(ticks), execSum / static_cast<double>(ticks), maxExec);
    return 0;
}
