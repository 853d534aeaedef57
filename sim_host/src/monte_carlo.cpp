// SPDX-License-Identifier: MIT
#include "sim/monte_carlo.hpp"

#include <cstdio>
#include <stdexcept>

#include "hal_host/csv_telemetry.hpp"
#include "sim/controllers.hpp"
#include "sim/parallel.hpp"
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

    const auto runTrials = [&](std::size_t j, std::string& jobError) {
        const int t = mine[j];
        const std::uint64_t seed = trialSeed(options.seed, static_cast<std::uint64_t>(t));
        const std::vector<ObstacleSpec> obstacles = perturbObstacles(scenario, seed);
        for (std::size_t c = 0; c < nc; ++c) {
            const ControllerSpec& spec = kControllers[static_cast<std::size_t>(options.controllers[c])];
            TrialMetrics m;
            if (options.traceDir.empty()) {
                hal::Telemetry* telemetry =
                    options.telemetryFor ? options.telemetryFor(t, options.controllers[c]) : nullptr;
                m = runTrial(scenario, obstacles, spec, risk.zAtTick, risk.faultedAtTick, telemetry, seed);
            } else {
                char name[128];
                std::snprintf(name, sizeof name, "/trace_%s_t%04d.csv", std::string(spec.name).c_str(), t);
                const std::string path = options.traceDir + name;
                hal::host::CsvTelemetry csv(path, static_cast<int>(obstacles.size()));
                if (!csv.ok()) {
                    jobError = path + ": cannot create trace file";
                    return false;
                }
                m = runTrial(scenario, obstacles, spec, risk.zAtTick, risk.faultedAtTick, &csv, seed);
                if (!csv.finish()) {
                    jobError = path + ": write failed";
                    return false;
                }
            }
            m.trial = t;
            m.seed = seed;
            slots[j * nc + c] = m;
        }
        return true;
    };
    const auto runOne = [&](std::size_t j, std::string& jobError) {
        try {
            return runTrials(j, jobError);
        } catch (const std::exception& e) {  // a plant that cannot be built (a bad MJCF file)
            jobError = e.what();
            return false;
        }
    };
    if (!runIndexed(mine.size(), options.jobs, runOne, error)) {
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
