// SPDX-License-Identifier: MIT
#include "sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/controllers.hpp"
#include "sim/json.hpp"
#include "sim/parallel.hpp"
#include "sim/rng.hpp"
#include "sites.hpp"

namespace sweep {
namespace {

constexpr double kWallClearM = 0.5;      // start/goal this far from every wall
constexpr double kObstacleClearM = 0.4;  // ... and this far outside every fully inflated obstacle
constexpr int kMaxDraws = 200;           // rejection-sampling budget per point (bounded)

double clearance(const sim::Scenario& s, double x, double y) {
    double best = std::min(std::min(x, s.arenaWidthM - x), std::min(y, s.arenaHeightM - y)) - kWallClearM;
    for (const auto& o : s.obstacles) {
        best = std::min(best, std::hypot(x - o.center.x, y - o.center.y) - (o.radiusM + o.dBaseM) - kObstacleClearM);
    }
    return best;
}

bool drawFreePoint(sim::Rng& rng, const sim::Scenario& s, sim::Point& out, const sim::Point* awayFrom,
                   double minDistM) {
    for (int i = 0; i < kMaxDraws; ++i) {
        const sim::Point p{rng.uniform(kWallClearM, s.arenaWidthM - kWallClearM),
                           rng.uniform(kWallClearM, s.arenaHeightM - kWallClearM)};
        if (clearance(s, p.x, p.y) < 0.0) {
            continue;
        }
        if (awayFrom != nullptr && std::hypot(p.x - awayFrom->x, p.y - awayFrom->y) < minDistM) {
            continue;
        }
        out = p;
        return true;
    }
    return false;
}

}  // namespace

Field makeField(const FieldOptions& options, std::uint64_t seed) {
    sim::Rng rng(seed);
    Field field;
    sim::Scenario& s = field.scenario;
    s.name = "random-field";
    s.arenaWidthM = rng.uniform(options.roomMinM, options.roomMaxM);
    s.arenaHeightM = rng.uniform(options.roomMinM, options.roomMaxM);
    s.boundaryWalls = true;
    const double w = s.arenaWidthM;
    const double h = s.arenaHeightM;
    s.walls = {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
    s.perturbationFactor = 0.0;

    // Start and goal first (in an empty room), then obstacles that keep clear of both.
    sim::Point start;
    sim::Point goal;
    (void)drawFreePoint(rng, s, start, nullptr, 0.0);
    if (!drawFreePoint(rng, s, goal, &start, 2.0)) {
        goal = {w - start.x, h - start.y};  // the mirror point: far enough in any room >= 5 m
    }
    const int span = options.maxObstacles - options.minObstacles + 1;
    const int count = options.minObstacles + static_cast<int>(rng.uniform01() * span);
    for (int i = 0; i < count; ++i) {
        for (int draw = 0; draw < kMaxDraws; ++draw) {
            sim::ObstacleSpec o;
            o.radiusM = rng.uniform(options.radiusMinM, options.radiusMaxM);
            o.dBaseM = rng.uniform(0.0, options.dBaseMaxM);
            o.center = {rng.uniform(0.0, w), rng.uniform(0.0, h)};
            const double keep = o.radiusM + o.dBaseM + kObstacleClearM;
            if (std::hypot(o.center.x - start.x, o.center.y - start.y) < keep ||
                std::hypot(o.center.x - goal.x, o.center.y - goal.y) < keep) {
                continue;
            }
            s.obstacles.push_back(o);
            break;
        }
    }
    s.startX = start.x;
    s.startY = start.y;
    s.startThetaRad = rng.uniform(-M_PI, M_PI);
    s.startVMps = 0.0;
    s.waypoints = {goal};
    s.reachToleranceM = 0.25;
    const double distM = std::hypot(goal.x - start.x, goal.y - start.y);
    s.timeLimitS = std::ceil(3.0 * distM / s.controller.vDesMps + 10.0);

    // Audio risk: alternating OFF/ON phases of exponential length (the inflation switches).
    const int ticks = sim::tickBudget(s);
    field.zAtTick.assign(static_cast<std::size_t>(ticks) + 1, 0.0f);
    const double dtS = s.controller.dtS;
    double t = 0.0;
    bool on = rng.uniform01() < 0.5;
    while (t < ticks * dtS) {
        const double phase = -options.meanRiskPhaseS * std::log(1.0 - rng.uniform01());
        const int from = static_cast<int>(std::ceil(t / dtS));
        const int to = std::min(ticks, static_cast<int>(std::ceil((t + phase) / dtS)) - 1);
        for (int k = from; k <= to; ++k) {
            field.zAtTick[static_cast<std::size_t>(k)] = on ? 1.0f : 0.0f;
        }
        t += phase;
        on = !on;
    }
    if (options.risk != FieldOptions::Risk::Switching) {
        field.zAtTick.assign(field.zAtTick.size(), options.risk == FieldOptions::Risk::On ? 1.0f : 0.0f);
    }
    return field;
}

std::vector<ControllerTotals> runSweep(const SweepOptions& options) {
    const std::size_t nc = options.controllers.size();
    const bool replay = !options.replaySeeds.empty();
    const auto trials = replay ? options.replaySeeds.size() : static_cast<std::size_t>(options.trials);
    std::vector<sim::TrialMetrics> slots(trials * nc);
    std::vector<std::uint64_t> seeds(trials);
    sim::runIndexed(trials, options.jobs, [&](std::size_t t) {
        const std::uint64_t seed = replay ? options.replaySeeds[t] : sim::trialSeed(options.seed, t);
        seeds[t] = seed;
        const Field field = makeField(options.field, seed);
        for (std::size_t c = 0; c < nc; ++c) {
            const auto& spec = sim::kControllers[static_cast<std::size_t>(options.controllers[c])];
            slots[t * nc + c] =
                sim::runTrial(field.scenario, field.scenario.obstacles, spec, field.zAtTick, {}, nullptr);
        }
    });

    std::vector<ControllerTotals> totals(nc);
    for (std::size_t c = 0; c < nc; ++c) {
        totals[c].controller = options.controllers[c];
    }
    for (std::size_t t = 0; t < trials; ++t) {  // trial order: independent of the thread count
        for (std::size_t c = 0; c < nc; ++c) {
            const sim::TrialMetrics& m = slots[t * nc + c];
            ControllerTotals& a = totals[c];
            if (replay) {
                const auto& spec = sim::kControllers[static_cast<std::size_t>(options.controllers[c])];
                std::printf(
                    "seed %llu %-16s success %d deadlock %d min_dist %.6f m inside %.4f s infeasible %u "
                    "ticks %u\n",
                    static_cast<unsigned long long>(seeds[t]), std::string(spec.name).c_str(), m.success ? 1 : 0,
                    m.deadlock ? 1 : 0, m.minSignedDistanceM, m.violationTimeS, m.qpInfeasibleSteps, m.ticks);
            }
            ++a.trials;
            a.successes += m.success ? 1 : 0;
            a.deadlocks += m.deadlock ? 1 : 0;
            a.violatingTrials += m.violationTimeS > 0.0 ? 1 : 0;
            a.violationTimeS += m.violationTimeS;
            if (m.minSignedDistanceM < a.minSignedDistanceM) {
                a.minSignedDistanceM = m.minSignedDistanceM;
                a.worstSeed = seeds[t];
            }
            a.inflatedViolatingTrials += m.violationTimeInflatedS > 0.0 ? 1 : 0;
            a.wallContactTrials += m.wallContacts > 0 ? 1 : 0;
            a.infeasibleSteps += m.qpInfeasibleSteps;
            a.invalidInputSteps += m.invalidInputSteps;
            a.timeS += m.completionTimeS;
        }
    }
    return totals;
}

namespace {

double pct(long n, long d) { return d > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(d) : 0.0; }

}  // namespace

std::string totalsJson(const SweepOptions& o, const std::vector<ControllerTotals>& totals) {
    using sim::json::Json;
    Json doc;
    doc["trials"] = o.trials;
    doc["seed"] = o.seed;
    doc["obstacles"] = Json::array({o.field.minObstacles, o.field.maxObstacles});
    Json& controllers = doc["controllers"] = Json::array();
    for (const auto& a : totals) {
        controllers.push_back(
            Json{{"name", std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name)},
                 {"trials", a.trials},
                 {"successes", a.successes},
                 {"deadlocks", a.deadlocks},
                 {"violating_trials", a.violatingTrials},
                 {"violation_time_s", sim::json::rounded(a.violationTimeS, 9)},
                 {"min_signed_distance_m", sim::json::rounded(a.minSignedDistanceM, 9)},
                 {"worst_seed", a.worstSeed},
                 {"inflated_violating_trials", a.inflatedViolatingTrials},
                 {"wall_contact_trials", a.wallContactTrials},
                 {"infeasible_steps", a.infeasibleSteps},
                 {"invalid_input_steps", a.invalidInputSteps}});
    }
    return sim::json::text(doc);
}

int sweepMain(int argc, char** argv) {
    if (argc >= 2 && std::string(argv[1]) == "sites") {
        return sitesMain(argc - 1, argv + 1);
    }
    CLI::App app{
        "Safety at scale: random walled rooms with 1..16 static obstacles and a switching audio risk; "
        "every barrier controller on each field. Exit 1 if any spent time inside a physical radius. "
        "`earshot-sweep sites --help`: the sweep over what users set, with a solvability oracle.",
        "earshot-sweep"};
    SweepOptions options;
    std::string controllers = "barrier";
    std::string jsonPath;
    app.add_option("--trials", options.trials, "random fields")->check(CLI::Range(1L, 100000000L));
    app.add_option("--seed", options.seed, "study seed (trial t uses trialSeed(seed, t))");
    app.add_option("--jobs,-j", options.jobs, "worker threads (0: all cores)")->check(CLI::Range(0, 64));
    app.add_option("--controllers", controllers, "'barrier' (all but nominal), 'all' or names, comma-separated");
    app.add_option("--max-obstacles", options.field.maxObstacles, "obstacles per field: 1..N")
        ->check(CLI::Range(1, 64));
    std::string risk = "switching";
    app.add_option("--risk", risk, "audio risk z: switching (random ON/OFF phases), off (z = 0) or on (z = 1)")
        ->check(CLI::IsMember({"switching", "off", "on"}));
    app.add_option("--replay", options.replaySeeds, "run only these trial seeds (printed per trial)");
    std::uint64_t dumpSeed = 0;
    auto* dump = app.add_option("--dump-toml", dumpSeed,
                                "print the field of this trial seed as a scenario TOML (for earshot-sim run --trace) "
                                "and exit; with --risk switching its schedule is an ideal [audio] timeline");
    app.add_option("--json", jsonPath, "also write the totals as JSON (temp file, then rename)");
    if (const auto exit = sim::parseCommandLine(app, argc, argv)) {
        return *exit;
    }
    options.field.risk = risk == "off"  ? FieldOptions::Risk::Off
                         : risk == "on" ? FieldOptions::Risk::On
                                        : FieldOptions::Risk::Switching;
    if (dump->count() > 0) {
        const Field field = makeField(options.field, dumpSeed);
        const sim::Scenario& sc = field.scenario;
        std::printf("# earshot-sweep --dump-toml %llu (--risk switching: the schedule is the ideal timeline)\n",
                    static_cast<unsigned long long>(dumpSeed));
        std::printf("name = \"field-%llu\"\n[arena]\nwidth_m = %.17g\nheight_m = %.17g\nboundary_walls = true\n",
                    static_cast<unsigned long long>(dumpSeed), sc.arenaWidthM, sc.arenaHeightM);
        for (const auto& o : sc.obstacles) {
            std::printf("[[obstacles]]\ncenter = [%.17g, %.17g]\nradius_m = %.17g\nd_base_m = %.17g\n", o.center.x,
                        o.center.y, o.radiusM, o.dBaseM);
        }
        std::printf("[start]\nposition = [%.17g, %.17g]\nheading_rad = %.17g\nspeed_mps = 0.0\n", sc.startX, sc.startY,
                    sc.startThetaRad);
        std::printf("[route]\nwaypoints = [[%.17g, %.17g]]\nreach_tolerance_m = 0.25\ntime_limit_s = %.17g\n",
                    sc.waypoints[0].x, sc.waypoints[0].y, sc.timeLimitS);
        std::printf("[perturbation]\ncenter_factor = 0.0\n");
        // The risk schedule as an ideal timeline: ON runs of ticks [k0, k1] as [k0 - 1/2, k1 + 1/2] dt.
        std::string timeline;
        const double dtS = sc.controller.dtS;
        for (std::size_t k = 0; k < field.zAtTick.size(); ++k) {
            if (field.zAtTick[k] > 0.5f && (k == 0 || field.zAtTick[k - 1] <= 0.5f)) {
                std::size_t end = k;
                while (end + 1 < field.zAtTick.size() && field.zAtTick[end + 1] > 0.5f) {
                    ++end;
                }
                char buf[96];
                std::snprintf(buf, sizeof buf, "%s[%.6f, %.6f]", timeline.empty() ? "" : ", ",
                              std::max(0.0, (static_cast<double>(k) - 0.5) * dtS),
                              (static_cast<double>(end) + 0.5) * dtS);
                timeline += buf;
            }
        }
        if (!timeline.empty()) {
            std::printf("[audio]\ntimeline = [%s]\nrender = \"ideal\"\n", timeline.c_str());
        }
        return 0;
    }
    if (!options.replaySeeds.empty()) {
        options.trials = static_cast<long>(options.replaySeeds.size());
    }
    std::string controllerError;
    if (!sim::parseControllers(controllers, options.controllers, controllerError)) {
        std::fprintf(stderr, "earshot-sweep: --controllers: %s\n", controllerError.c_str());
        return 2;
    }

    if (!jsonPath.empty()) {  // fail before the run, not after it
        const hal::host::AtomicFile probe(jsonPath);
        if (!probe.ok()) {
            std::fprintf(stderr, "earshot-sweep: %s: cannot create output file\n", jsonPath.c_str());
            return 2;
        }
    }
    const std::vector<ControllerTotals> totals = runSweep(options);
    std::printf("sweep: %ld random fields (seed %llu), %d..%d obstacles, walled rooms %.0f-%.0f m, risk %s\n",
                options.trials, static_cast<unsigned long long>(options.seed), options.field.minObstacles,
                options.field.maxObstacles, options.field.roomMinM, options.field.roomMaxM, risk.c_str());
    std::printf("%-16s %8s %9s %9s %11s %12s %13s %10s %10s %11s\n", "controller", "trials", "success%", "deadlock%",
                "violating", "inside_s", "min_dist_m", "infl_viol%", "wall_hit%", "infeasible");
    bool unsafe = false;
    for (const auto& a : totals) {
        const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
        std::printf("%-16s %8ld %9.2f %9.2f %11ld %12.6f %13.6f %10.2f %10.2f %11ld\n", std::string(spec.name).c_str(),
                    a.trials, pct(a.successes, a.trials), pct(a.deadlocks, a.trials), a.violatingTrials,
                    a.violationTimeS, a.minSignedDistanceM, pct(a.inflatedViolatingTrials, a.trials),
                    pct(a.wallContactTrials, a.trials), a.infeasibleSteps);
        if (spec.mode != earshot::safety::BarrierMode::Nominal && a.violatingTrials > 0) {
            unsafe = true;
        }
    }
    if (!jsonPath.empty()) {
        std::string error;
        if (!hal::host::writeFileAtomic(jsonPath, totalsJson(options, totals), error)) {
            std::fprintf(stderr, "earshot-sweep: %s\n", error.c_str());
            return 2;
        }
    }
    if (unsafe) {
        for (const auto& a : totals) {
            const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
            if (spec.mode != earshot::safety::BarrierMode::Nominal && a.violatingTrials > 0) {
                std::fprintf(stderr,
                             "earshot-sweep: %s entered a physical radius in %ld of %ld trials (worst %.6f m, "
                             "trial seed %llu)\n",
                             std::string(spec.name).c_str(), a.violatingTrials, a.trials, a.minSignedDistanceM,
                             static_cast<unsigned long long>(a.worstSeed));
            }
        }
        return 1;
    }
    return 0;
}

}  // namespace sweep
