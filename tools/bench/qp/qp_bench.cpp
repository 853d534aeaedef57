// SPDX-License-Identifier: MIT
// QP benchmark: per-solve latency over many distinct random instances (qp_instances.hpp),
// timed one solve at a time with a serialised TSC, pinned to one
// core. Prints figures; never fails on timing.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_clock.hpp"
#include "bench_json.hpp"
#include "earshot/qp/qp2.hpp"
#include "hal_host/atomic_file.hpp"
#include "qp_instances.hpp"
#include "qp_timing.hpp"

using earshot::Vec2f;
namespace qp = earshot::qp;

namespace {

struct Row {
    int m;
    bench::Summary ns;
    double batchMeanNs;
    int optimal;
    double repeatMin;  // the spread of the per-repeat medians
    double repeatMax;
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot QP benchmark: per-solve latency over distinct instances"};
    int instances = 20000;
    int passes = 3;
    int repeats = 5;
    std::string jsonPath;
    std::vector<int> sizes{2, 4, 8, 16};
    app.add_option("--m", sizes, "numbers of half-planes to measure")->check(CLI::Range(0, qp::kMaxHalfPlanes));
    app.add_option("--instances", instances, "distinct instances per m")->check(CLI::PositiveNumber);
    app.add_option("--passes", passes, "timed passes over the instances per repeat (each solve timed)")
        ->check(CLI::PositiveNumber);
    app.add_option("--repeats", repeats,
                   "repeats, interleaved over m so a burst of load on this shared VM does not land on one m")
        ->check(CLI::PositiveNumber);
    app.add_option("--json", jsonPath, "also write the figures as JSON to this file");
    CLI11_PARSE(app, argc, argv);

    const int core = bench::pinToCore();
    const bench::TscTimer timer = bench::calibrateTsc();
    volatile float sink = 0.0f;

    struct Series {
        std::vector<qp::Problem> problems;
        std::vector<double> samples;        // every timed solve, all repeats
        std::vector<double> repeatMedians;  // one per repeat
        double batchNs = 0.0;               // untimed sweeps, summed over repeats
        int optimal = 0;
    };
    std::vector<Series> series(sizes.size());
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        const int m = sizes[k];
        series[k].problems = bench::makeQpInstances(m, instances, 0xBE7C4000u + static_cast<unsigned>(m));
        series[k].samples.reserve(static_cast<std::size_t>(instances) * static_cast<std::size_t>(passes) *
                                  static_cast<std::size_t>(repeats));
    }
    for (int rep = 0; rep < repeats; ++rep) {
        for (auto& ser : series) {
            bench::QpSweep sweep = bench::timeQpSolves(ser.problems, passes, timer, sink);
            ser.optimal += sweep.optimal;
            ser.batchNs += sweep.untimedNs;
            ser.samples.insert(ser.samples.end(), sweep.ns.begin(), sweep.ns.end());
            ser.repeatMedians.push_back(bench::summarise(sweep.ns).median);
        }
    }
    std::vector<Row> rows;
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        Series& ser = series[k];
        const auto spread = std::minmax_element(ser.repeatMedians.begin(), ser.repeatMedians.end());
        rows.push_back({sizes[k], bench::summarise(ser.samples), ser.batchNs / double(instances) / double(repeats),
                        ser.optimal, *spread.first, *spread.second});
    }

    // DAQP warm median, measured elsewhere (another machine, double precision, another harness):
    // a reference for orders of magnitude, not a side-by-side measurement (docs/qp.md, "Peers").
    auto daqpMedianNs = [](int m) {
        switch (m) {
            case 2: return "91";
            case 4: return "131";
            case 8: return "230";
            case 16: return "321";
            default: return "-";
        }
    };
    std::printf("# QP solve latency (earshot::qp::solve, float)\n\n");
    std::printf("Machine: %s; pinned to core %d; TSC %.3f GHz; timer overhead %.0f ticks subtracted.\n",
                bench::machineDescription().c_str(), core, timer.ticksPerNs, timer.overheadTicks);
    std::printf(
        "Instances: %d distinct random feasible per m, %d timed passes each, %d repeats interleaved "
        "over m.\n\n",
        instances, passes, repeats);
    std::printf(
        "| m | median ns | p99 ns | max ns | repeat medians ns (min-max) | mean ns (untimed sweep) | feasible | "
        "DAQP warm median ns (measured elsewhere) |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        std::printf("| %d | %.1f | %.1f | %.1f | %.1f-%.1f | %.1f | %d/%zu | %s |\n", r.m, r.ns.median, r.ns.p99,
                    r.ns.max, r.repeatMin, r.repeatMax, r.batchMeanNs, r.optimal, r.ns.count, daqpMedianNs(r.m));
    }
    if (!jsonPath.empty()) {
        bench::Json doc;
        doc["benchmark"] = "qp";
        doc["machine"] = bench::machineDescription();
        doc["instances"] = instances;
        doc["passes"] = passes;
        doc["repeats"] = repeats;
        bench::Json& results = doc["results"] = bench::Json::array();
        for (const Row& r : rows) {
            results.push_back({{"m", r.m},
                               {"median_ns", r.ns.median},
                               {"p99_ns", r.ns.p99},
                               {"max_ns", r.ns.max},
                               {"repeat_median_min_ns", r.repeatMin},
                               {"repeat_median_max_ns", r.repeatMax},
                               {"mean_ns", r.batchMeanNs}});
        }
        std::string error;
        if (!hal::host::writeFileAtomic(jsonPath, bench::jsonText(doc), error)) {
            std::fprintf(stderr, "qp_bench: %s\n", error.c_str());
            return 1;
        }
    }
    return sink == 12345.0f ? 3 : 0;  // uses the sink so the solves cannot be elided
}
