// SPDX-License-Identifier: MIT
// QP benchmark: per-solve latency over many distinct random instances (drawn as in
// ../shared/docs/qp-notes.md), timed one solve at a time with a serialised TSC, pinned to one
// core. Prints figures; never fails on timing.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

#include "bench_clock.hpp"
#include "qp_instances.hpp"
#include "earshot/qp/qp2.hpp"

using earshot::Vec2f;
namespace qp = earshot::qp;

namespace {


struct Row {
    int m;
    bench::Summary ns;
    double batchMeanNs;
    int optimal;
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot QP benchmark: per-solve latency over distinct instances"};
    int instances = 20000;
    int passes = 3;
    std::string jsonPath;
    std::vector<int> sizes{2, 4, 8, 16};
    app.add_option("--m", sizes, "numbers of half-planes to measure")->check(CLI::Range(0, qp::kMaxHalfPlanes));
    app.add_option("--instances", instances, "distinct instances per m")->check(CLI::PositiveNumber);
    app.add_option("--passes", passes, "passes over the instances (each solve timed)")->check(CLI::PositiveNumber);
    app.add_option("--json", jsonPath, "also write the figures as JSON to this file");
    CLI11_PARSE(app, argc, argv);

    const int core = bench::pinToCore();
    const double tpn = bench::ticksPerNs();
    const double overhead = bench::timerOverheadTicks();
    std::vector<Row> rows;
    volatile float sink = 0.0f;

    for (const int m : sizes) {
        const auto problems = bench::makeQpInstances(m, instances, 0xBE7C4000u + static_cast<unsigned>(m));
        // Warm-up pass (caches, branch predictors on the code, not on one instance).
        for (const auto& p : problems) sink = sink + qp::solve(p).u.x();
        std::vector<double> samples;
        samples.reserve(static_cast<std::size_t>(instances) * static_cast<std::size_t>(passes));
        int optimal = 0;
        for (int pass = 0; pass < passes; ++pass) {
            for (const auto& p : problems) {
                const auto t0 = bench::ticksBegin();
                const qp::Result r = qp::solve(p);
                const auto t1 = bench::ticksEnd();
                sink = sink + r.u.x();
                optimal += r.status == qp::Status::Optimal ? 1 : 0;
                samples.push_back(std::max(0.0, (double(t1 - t0) - overhead) / tpn));
            }
        }
        // Mean without per-call timers: one timed sweep over all instances.
        const auto b0 = bench::ticksBegin();
        for (const auto& p : problems) sink = sink + qp::solve(p).u.y();
        const auto b1 = bench::ticksEnd();
        rows.push_back({m, bench::summarise(samples), double(b1 - b0) / tpn / double(instances), optimal});
    }

    auto daqpMedianNs = [](int m) {  // qp-notes.md peer figures (DAQP, warm, median)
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
                bench::machineDescription().c_str(), core, tpn, overhead);
    std::printf("Instances: %d distinct per m (qp-notes.md generator), %d timed passes each.\n\n", instances, passes);
    std::printf("| m | median ns | p99 ns | max ns | mean ns (untimed sweep) | feasible | DAQP median ns (peer) |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        std::printf("| %d | %.1f | %.1f | %.1f | %.1f | %d/%zu | %s |\n", r.m, r.ns.median, r.ns.p99, r.ns.max,
                    r.batchMeanNs, r.optimal, r.ns.count, daqpMedianNs(r.m));
    }
    if (!jsonPath.empty()) {
        const std::string tmp = jsonPath + ".tmp";
        std::ofstream out(tmp);
        out << "{\"benchmark\": \"qp\", \"machine\": \"" << bench::machineDescription() << "\", \"instances\": "
            << instances << ", \"passes\": " << passes << ", \"results\": [";
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const Row& r = rows[i];
            out << (i ? ", " : "") << "{\"m\": " << r.m << ", \"median_ns\": " << r.ns.median
                << ", \"p99_ns\": " << r.ns.p99 << ", \"max_ns\": " << r.ns.max
                << ", \"mean_ns\": " << r.batchMeanNs << "}";
        }
        out << "]}\n";
        out.close();
        if (!out || std::rename(tmp.c_str(), jsonPath.c_str()) != 0) {
            std::fprintf(stderr, "qp_bench: cannot write %s\n", jsonPath.c_str());
            std::remove(tmp.c_str());
            return 1;
        }
    }
    return sink == 12345.0f ? 3 : 0;  // uses the sink so the solves cannot be elided
}
