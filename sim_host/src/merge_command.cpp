// SPDX-License-Identifier: MIT
// earshot-sim merge SHARD.json...: recombines the JSON summaries of --shard runs. The result
// (table and JSON) is identical to that of the unsharded run, because summaries are recomputed
// from the per-trial records, whose doubles round-trip exactly (written with the fewest digits
// that read back to the same value).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/commands.hpp"
#include "sim/summary.hpp"

namespace sim {
namespace {

int fail(const std::string& message) { return commandFailure("earshot-sim merge", message); }

}  // namespace

int mergeCommand(int argc, char** argv) {
    CLI::App app{"Merge the JSON summaries of --shard runs into one (table on stdout)."};
    app.name("earshot-sim merge");
    std::vector<std::string> inputs;
    std::string jsonPath;
    app.add_option("shards", inputs, "JSON summaries written by earshot-sim run --shard K/N --json")->required();
    app.add_option("--json", jsonPath, "write the merged JSON summary here");
    if (const auto exit = parseCommandLine(app, argc, argv)) {
        return *exit;
    }

    std::vector<StudyResult> parts;
    for (const std::string& path : inputs) {
        std::ifstream in(path, std::ios::binary);
        if (!in) {
            return fail(path + ": cannot open");
        }
        std::ostringstream text;
        text << in.rdbuf();
        StudyResult r;
        std::string error;
        if (!fromJson(text.str(), r, error)) {
            return fail(path + ": " + error);
        }
        parts.push_back(std::move(r));
    }
    const StudyResult& first = parts.front();
    std::vector<bool> seen(static_cast<std::size_t>(first.shardCount), false);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const StudyResult& p = parts[i];
        if (p.scenario != first.scenario || p.trials != first.trials || p.seed != first.seed ||
            p.shardCount != first.shardCount || p.audio != first.audio || p.detector != first.detector ||
            p.controllers.size() != first.controllers.size()) {
            return fail(inputs[i] + ": not a shard of the same study as " + inputs[0] +
                        " (scenario, trials, seed, shard count, audio, detector and controllers must match)");
        }
        for (std::size_t c = 0; c < p.controllers.size(); ++c) {
            if (p.controllers[c].controller != first.controllers[c].controller) {
                return fail(inputs[i] + ": controllers differ from " + inputs[0]);
            }
        }
        if (p.shardIndex < 1 || p.shardIndex > p.shardCount) {
            return fail(inputs[i] + ": bad shard index");
        }
        if (seen[static_cast<std::size_t>(p.shardIndex - 1)]) {
            return fail(inputs[i] + ": shard " + std::to_string(p.shardIndex) + "/" + std::to_string(p.shardCount) +
                        " given twice");
        }
        seen[static_cast<std::size_t>(p.shardIndex - 1)] = true;
    }
    for (std::size_t k = 0; k < seen.size(); ++k) {
        if (!seen[k]) {
            return fail("shard " + std::to_string(k + 1) + "/" + std::to_string(first.shardCount) + " is missing");
        }
    }

    StudyResult merged = first;
    merged.shardIndex = 1;
    merged.shardCount = 1;
    for (std::size_t c = 0; c < merged.controllers.size(); ++c) {
        auto& all = merged.controllers[c].trials;
        all.clear();
        for (const StudyResult& p : parts) {
            all.insert(all.end(), p.controllers[c].trials.begin(), p.controllers[c].trials.end());
        }
        std::sort(all.begin(), all.end(),
                  [](const TrialMetrics& a, const TrialMetrics& b) { return a.trial < b.trial; });
        for (std::size_t k = 0; k < all.size(); ++k) {
            if (all[k].trial != static_cast<int>(k)) {
                return fail("trial " + std::to_string(k) + " missing or duplicated across the shards");
            }
        }
        if (static_cast<int>(all.size()) != merged.trials) {
            return fail("the shards hold " + std::to_string(all.size()) + " trials, the study has " +
                        std::to_string(merged.trials));
        }
    }
    std::string error;
    if (!jsonPath.empty() && !hal::host::writeFileAtomic(jsonPath, toJson(merged), error)) {
        return fail(error);
    }
    std::fputs(markdownTables(merged).c_str(), stdout);
    return 0;
}

}  // namespace sim
