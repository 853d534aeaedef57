// SPDX-License-Identifier: MIT
#include "sim/monte_carlo.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>

#include "hal_host/csv_telemetry.hpp"
#include "sim/controllers.hpp"
#include "sim/rng.hpp"

namespace sim {

bool runStudy(const Scenario& scenario, const RiskTimeline& risk, const StudyOptions& options, StudyResult& out,
              std::string& error) {
    out = StudyResult{};
    out.scenario = scenario.name;
    out.audio = risk.description;
    out.hasAudio = scenario.audio.kind != AudioKind::None;
    out.trials = options.trials;
    out.seed = options.seed;
    out.shardIndex = options.shardIndex;
    out.shardCount = options.shardCount;

    std::vector<int> mine;  // trial indices of this shard
    for (int t = options.shardIndex - 1; t < options.trials; t += options.shardCount) {
        mine.push_back(t);
    }
    const std::size_t nc = options.controllers.size();
    std::vector<TrialMetrics> slots(mine.size() * nc);

    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex errorMutex;
    auto worker = [&]() {
        for (;;) {
            const std::size_t j = next.fetch_add(1);
            if (j >= mine.size() || failed.load()) {
                return;
            }
            const int t = mine[j];
            const std::uint64_t seed = trialSeed(options.seed, static_cast<std::uint64_t>(t));
            const std::vector<ObstacleSpec> obstacles = perturbObstacles(scenario, seed);
            for (std::size_t c = 0; c < nc; ++c) {
                const ControllerSpec& spec = kControllers[static_cast<std::size_t>(options.controllers[c])];
                TrialMetrics m;
                if (options.traceDir.empty()) {
                    m = runTrial(scenario, obstacles, spec, risk.zAtTick, risk.faultedAtTick, nullptr);
                } else {
                    char name[128];
                    std::snprintf(name, sizeof name, "/trace_%s_t%04d.csv", std::string(spec.name).c_str(), t);
                    const std::string path = options.traceDir + name;
                    hal::host::CsvTelemetry csv(path, static_cast<int>(obstacles.size()));
                    if (!csv.ok()) {
                        std::lock_guard<std::mutex> lock(errorMutex);
                        error = path + ": cannot create trace file";
                        failed = true;
                        return;
                    }
                    m = runTrial(scenario, obstacles, spec, risk.zAtTick, risk.faultedAtTick, &csv);
                    if (!csv.finish()) {
                        std::lock_guard<std::mutex> lock(errorMutex);
                        error = path + ": write failed";
                        failed = true;
                        return;
                    }
                }
                m.trial = t;
                m.seed = seed;
                slots[j * nc + c] = m;
            }
        }
    };
    int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
    jobs = jobs < 1 ? 1 : jobs;
    if (jobs > static_cast<int>(mine.size())) {
        jobs = mine.empty() ? 1 : static_cast<int>(mine.size());
    }
    if (jobs == 1) {
        worker();
    } else {
        std::vector<std::thread> pool;
        for (int i = 0; i < jobs; ++i) {
            pool.emplace_back(worker);
        }
        for (auto& th : pool) {
            th.join();
        }
    }
    if (failed) {
        return false;
    }
    for (std::size_t c = 0; c < nc; ++c) {
        ControllerResults r;
        r.controller = options.controllers[c];
        for (std::size_t j = 0; j < mine.size(); ++j) {
            r.trials.push_back(slots[j * nc + c]);
        }
        out.controllers.push_back(std::move(r));
    }
    return true;
}

}  // namespace sim
