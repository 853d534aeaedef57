// SPDX-License-Identifier: MIT
#include "sites.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "hal_host/atomic_file.hpp"
#include "sim/command_line.hpp"
#include "sim/controllers.hpp"
#include "sim/json.hpp"
#include "sim/loop_config.hpp"
#include "sim/parallel.hpp"
#include "sim/rng.hpp"
#include "sim/trial.hpp"

namespace sweep {
namespace {

constexpr double kPointClearM = 0.1;      // start/waypoints this far outside full margins and wall clearances
constexpr double kMinLegM = 1.0;          // consecutive route points at least this far apart
constexpr int kMaxDraws = 200;            // rejection-sampling budget per item (bounded)
constexpr double kMinRoomPartM = 1.5;     // interior walls this far from the boundary and from each other
constexpr double kUnreachableByS = 30.0;  // "unreachable within 30 s"

double segmentDistance(sim::Point p, const sim::Wall& w) {
    const double dx = w.to.x - w.from.x;
    const double dy = w.to.y - w.from.y;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0.0 ? std::clamp(((p.x - w.from.x) * dx + (p.y - w.from.y) * dy) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(p.x - (w.from.x + t * dx), p.y - (w.from.y + t * dy));
}

double distance(sim::Point a, sim::Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// A point clear of every wall (obstacles come after the route points).
bool drawRoutePoint(sim::Rng& rng, const sim::Scenario& s, const sim::Point* awayFrom, sim::Point& out) {
    const double keep = s.controller.wallClearanceM + kPointClearM;
    for (int i = 0; i < kMaxDraws; ++i) {
        const sim::Point p{rng.uniform(keep, s.arenaWidthM - keep), rng.uniform(keep, s.arenaHeightM - keep)};
        bool clear = awayFrom == nullptr || distance(p, *awayFrom) >= kMinLegM;
        for (const auto& w : s.walls) {
            clear = clear && segmentDistance(p, w) >= keep;
        }
        if (clear) {
            out = p;
            return true;
        }
    }
    return false;
}

int drawCount(sim::Rng& rng, int lo, int hi) {
    return std::min(hi, lo + static_cast<int>(rng.uniform01() * (hi - lo + 1)));
}

/// Interior walls across the room, each of two segments around one doorway.
int drawInteriorWalls(sim::Rng& rng, int maxWalls, sim::Scenario& s) {
    const int count = drawCount(rng, 0, maxWalls);
    std::vector<std::pair<bool, double>> placed;  // (vertical, position)
    for (int k = 0; k < count; ++k) {
        const bool vertical = rng.uniform01() < 0.5;
        const double across = vertical ? s.arenaWidthM : s.arenaHeightM;
        const double along = vertical ? s.arenaHeightM : s.arenaWidthM;
        const double doorM = rng.uniform(0.8, 2.0);
        const double doorAtM = rng.uniform(0.2, along - doorM - 0.2);
        double pos = 0.0;
        bool ok = false;
        for (int draw = 0; draw < kMaxDraws && !ok; ++draw) {
            pos = rng.uniform(kMinRoomPartM, across - kMinRoomPartM);
            ok = std::none_of(placed.begin(), placed.end(), [&](const auto& p) {
                return p.first == vertical && std::abs(p.second - pos) < kMinRoomPartM;
            });
        }
        if (!ok) {
            continue;
        }
        placed.emplace_back(vertical, pos);
        const auto at = [&](double u) { return vertical ? sim::Point{pos, u} : sim::Point{u, pos}; };
        s.walls.push_back({at(0.0), at(doorAtM)});
        s.walls.push_back({at(doorAtM + doorM), at(along)});
    }
    return static_cast<int>(placed.size());
}

/// Points every 2 cm along the straight stop from the start state (v0^2 / (2 a_max) along the
/// heading), the start included: kept as clear as the route points, so a collision is never
/// inevitable from the start.
std::vector<sim::Point> brakingPath(const sim::Scenario& s) {
    const double lengthM = s.startVMps * s.startVMps / (2.0 * s.controller.aMax);
    const int steps = static_cast<int>(std::ceil(lengthM / 0.02));
    std::vector<sim::Point> path;
    for (int k = 0; k <= steps; ++k) {
        const double u = steps > 0 ? lengthM * k / steps : 0.0;
        path.push_back({s.startX + u * std::cos(s.startThetaRad), s.startY + u * std::sin(s.startThetaRad)});
    }
    return path;
}

/// 1..16 obstacles; about half attach to an earlier one at a centre distance from 0.8 (r1 + r2)
/// (overlapping) to r1 + r2 + d1 + d2 + 0.4 m, so clusters overlap, leave gaps narrower than the
/// margins, or leave a passable gap.
void drawObstacles(sim::Rng& rng, sim::Scenario& s) {
    const int count = drawCount(rng, 1, 16);
    std::vector<sim::Point> route = brakingPath(s);
    route.insert(route.end(), s.waypoints.begin(), s.waypoints.end());
    for (int i = 0; i < count; ++i) {
        for (int draw = 0; draw < kMaxDraws; ++draw) {
            sim::ObstacleSpec o;
            o.radiusM = rng.uniform(0.1, 0.8);
            o.dBaseM = rng.uniform(0.0, 0.3);
            if (!s.obstacles.empty() && rng.uniform01() < 0.5) {
                const auto& to =
                    s.obstacles[static_cast<std::size_t>(rng.uniform01() * static_cast<double>(s.obstacles.size()))];
                const double physical = o.radiusM + to.radiusM;
                const double d = rng.uniform(0.8 * physical, physical + o.dBaseM + to.dBaseM + 0.4);
                const double bearing = rng.uniform(-M_PI, M_PI);
                o.center = {to.center.x + d * std::cos(bearing), to.center.y + d * std::sin(bearing)};
            } else {
                o.center = {rng.uniform(0.0, s.arenaWidthM), rng.uniform(0.0, s.arenaHeightM)};
            }
            const bool inside =
                o.center.x >= 0.0 && o.center.x <= s.arenaWidthM && o.center.y >= 0.0 && o.center.y <= s.arenaHeightM;
            const bool clear = std::all_of(route.begin(), route.end(), [&](const sim::Point& p) {
                return distance(p, o.center) >= o.radiusM + o.dBaseM + kPointClearM;
            });
            if (inside && clear) {
                s.obstacles.push_back(o);
                break;
            }
        }
    }
}

/// printf onto a string (the TOML writer's lines).
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* format, ...) {
    char buf[512];
    std::va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(buf, sizeof buf, format, args);
    va_end(args);
    out.append(buf, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}

}  // namespace

Site makeSite(const SiteOptions& options, std::uint64_t seed) {
    sim::Rng rng(seed);
    Site site;
    sim::Scenario& s = site.scenario;
    s.name = "site-" + std::to_string(seed);
    s.arenaWidthM = rng.uniform(5.0, 12.0);
    s.arenaHeightM = rng.uniform(5.0, 12.0);
    s.boundaryWalls = true;
    const double w = s.arenaWidthM;
    const double h = s.arenaHeightM;
    s.walls = {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
    s.perturbationFactor = 0.0;
    auto& c = s.controller;
    c.dtS = rng.uniform(0.02, 0.2);
    c.c1 = rng.uniform(1.0, 5.0);
    c.c2 = rng.uniform(0.5, 3.0);
    c.k1 = rng.uniform(0.5, 2.0);
    c.k2 = rng.uniform(0.5, 2.0);
    c.vDesMps = rng.uniform(0.3, 1.2);
    c.aMax = rng.uniform(1.0, 4.0);
    c.omegaMax = rng.uniform(0.5, 2.0);
    c.aspect = rng.uniform(1.2, 2.5);
    const double riskDraw = rng.uniform01();
    switch (options.risk) {
        case SiteOptions::Risk::Mixed:
            site.risk = riskDraw < 1.0 / 3.0   ? SiteRisk::Off
                        : riskDraw < 2.0 / 3.0 ? SiteRisk::On
                                               : SiteRisk::Switching;
            break;
        case SiteOptions::Risk::Off: site.risk = SiteRisk::Off; break;
        case SiteOptions::Risk::On: site.risk = SiteRisk::On; break;
        case SiteOptions::Risk::Switching: site.risk = SiteRisk::Switching; break;
    }
    site.interiorWalls = drawInteriorWalls(rng, options.maxInteriorWalls, s);

    // Route points first (clear of the walls), then obstacles that keep clear of them.
    sim::Point start{w / 2, h / 2};
    (void)drawRoutePoint(rng, s, nullptr, start);
    s.startX = start.x;
    s.startY = start.y;
    // Any heading and speed whose straight stop keeps clear of the walls (at rest if none is found).
    const double wallKeep = c.wallClearanceM + kPointClearM;
    bool stoppable = false;
    for (int draw = 0; draw < kMaxDraws && !stoppable; ++draw) {
        s.startThetaRad = rng.uniform(-M_PI, M_PI);
        s.startVMps = rng.uniform(0.0, 1.5 * c.vDesMps);
        const std::vector<sim::Point> stop = brakingPath(s);
        stoppable = std::all_of(stop.begin(), stop.end(), [&](const sim::Point& p) {
            return std::all_of(s.walls.begin(), s.walls.end(),
                               [&](const sim::Wall& wall) { return segmentDistance(p, wall) >= wallKeep; });
        });
    }
    if (!stoppable) {
        s.startVMps = 0.0;
    }
    const int waypoints = drawCount(rng, 1, 5);
    sim::Point previous = start;
    for (int k = 0; k < waypoints; ++k) {
        sim::Point p;
        if (!drawRoutePoint(rng, s, &previous, p)) {
            break;
        }
        s.waypoints.push_back(p);
        previous = p;
    }
    if (s.waypoints.empty()) {  // not seen: a room >= 5 m always has a point 1 m away
        s.waypoints.push_back({w - start.x, h - start.y});
    }
    s.reachToleranceM = 0.25;
    drawObstacles(rng, s);

    const sim::GridOracle oracle(sim::gridWorldOf(s, options.clearanceM, options.cellM));
    site.oracle = oracle.solve(start, s.waypoints);
    if (!site.oracle.solvable) {
        const sim::GridOracle open(sim::gridWorldOf(s, 0.0, options.cellM));
        site.borderline = open.solve(start, s.waypoints).solvable;
    }
    double lengthM = 0.0;
    sim::Point from = start;
    for (std::size_t k = 0; k < s.waypoints.size(); ++k) {
        const auto& leg = site.oracle.legs[k];
        lengthM += leg.solvable ? leg.lengthM : distance(from, s.waypoints[k]);
        from = s.waypoints[k];
    }
    s.timeLimitS = std::min(3600.0, std::ceil(std::max(60.0, 3.0 * lengthM / c.vDesMps + 20.0)));
    // The robot (after every draw, so the site's geometry does not depend on it).
    s.plant = options.plant;
    const auto finishRobot = [&] {
        const sim::TrialImperfections drawn = sim::drawImperfections(s.imperfections, seed);
        const auto plus = static_cast<std::size_t>(sim::findController("circular-plus"));
        site.robustMarginM = static_cast<double>(sim::robustMarginOf(s, sim::kControllers[plus], &drawn).total);
        if (!site.oracle.solvable || site.robustMarginM <= 0.0) {
            site.solvableWithMargin = site.oracle.solvable;
            return;
        }
        sim::Scenario grown = s;
        for (auto& o : grown.obstacles) o.radiusM += site.robustMarginM;
        grown.controller.wallClearanceM += site.robustMarginM;
        site.solvableWithMargin = sim::GridOracle(sim::gridWorldOf(grown, options.clearanceM, options.cellM))
                                      .solve(start, s.waypoints)
                                      .solvable;
    };
    s.robust.enabled = options.robust;
    if (options.imperfect) {
        auto& im = s.imperfections;
        im.positionSigmaM = {0.0, 0.02};
        im.headingSigmaRad = {0.0, M_PI / 180.0};
        im.speedSigmaMps = {0.0, 0.05};
        im.latencyS = {0.0, 0.05};
        if (options.plant == sim::PlantModel::Mujoco) {
            im.lagS = {0.0, 0.15};  // a drive lag needs the MuJoCo robot's drive model
        }
    }
    finishRobot();

    // Audio risk: alternating OFF/ON phases of exponential length (the inflation switches), as
    // makeField draws them; static risk is all 0 or all 1.
    const int ticks = sim::tickBudget(s);
    site.zAtTick.assign(static_cast<std::size_t>(ticks) + 1, site.risk == SiteRisk::On ? 1.0f : 0.0f);
    if (site.risk == SiteRisk::Switching) {
        double t = 0.0;
        bool on = rng.uniform01() < 0.5;
        while (t < ticks * c.dtS) {
            const double phase = -options.meanRiskPhaseS * std::log(1.0 - rng.uniform01());
            const int fromTick = static_cast<int>(std::ceil(t / c.dtS));
            const int toTick = std::min(ticks, static_cast<int>(std::ceil((t + phase) / c.dtS)) - 1);
            for (int k = fromTick; k <= toTick; ++k) {
                site.zAtTick[static_cast<std::size_t>(k)] = on ? 1.0f : 0.0f;
            }
            t += phase;
            on = !on;
        }
    }
    return site;
}

std::string siteToml(const Site& site, std::uint64_t seed) {
    const sim::Scenario& s = site.scenario;
    std::string out;
    const char* risk = site.risk == SiteRisk::Off ? "off" : site.risk == SiteRisk::On ? "on" : "switching";
    appendf(out, "# earshot-sweep sites --dump-toml %llu (risk %s; oracle: %s, %.3f m)\n",
            static_cast<unsigned long long>(seed), risk, site.oracle.solvable ? "solvable" : "unsolvable",
            site.oracle.totalLengthM);
    appendf(out, "name = \"site-%llu\"\n[arena]\nwidth_m = %.17g\nheight_m = %.17g\nboundary_walls = true\n",
            static_cast<unsigned long long>(seed), s.arenaWidthM, s.arenaHeightM);
    for (std::size_t k = 4; k < s.walls.size(); ++k) {  // the first four are the boundary
        appendf(out, "[[walls]]\nfrom = [%.17g, %.17g]\nto = [%.17g, %.17g]\n", s.walls[k].from.x, s.walls[k].from.y,
                s.walls[k].to.x, s.walls[k].to.y);
    }
    for (const auto& o : s.obstacles) {
        appendf(out, "[[obstacles]]\ncenter = [%.17g, %.17g]\nradius_m = %.17g\nd_base_m = %.17g\n", o.center.x,
                o.center.y, o.radiusM, o.dBaseM);
    }
    appendf(out, "[start]\nposition = [%.17g, %.17g]\nheading_rad = %.17g\nspeed_mps = %.17g\n", s.startX, s.startY,
            s.startThetaRad, s.startVMps);
    out += "[route]\nwaypoints = [";
    for (std::size_t k = 0; k < s.waypoints.size(); ++k) {
        appendf(out, "%s[%.17g, %.17g]", k == 0 ? "" : ", ", s.waypoints[k].x, s.waypoints[k].y);
    }
    appendf(out, "]\nreach_tolerance_m = %.17g\ntime_limit_s = %.17g\n", s.reachToleranceM, s.timeLimitS);
    const auto& c = s.controller;
    appendf(out, "[controller]\nc1 = %.17g\nc2 = %.17g\ndt_s = %.17g\nv_des_mps = %.17g\nk1 = %.17g\nk2 = %.17g\n",
            c.c1, c.c2, c.dtS, c.vDesMps, c.k1, c.k2);
    appendf(out, "a_max_mps2 = %.17g\nomega_max_radps = %.17g\nellipse_aspect = %.17g\nwall_clearance_m = %.17g\n",
            c.aMax, c.omegaMax, c.aspect, c.wallClearanceM);
    appendf(out, "inflation_rate_per_s = %.17g\n[perturbation]\ncenter_factor = 0.0\n", c.inflationRatePerS);
    // The risk as an ideal timeline: ON runs of ticks [k0, k1] as [k0 - 1/2, k1 + 1/2] dt.
    std::string timeline;
    for (std::size_t k = 0; k < site.zAtTick.size(); ++k) {
        if (site.zAtTick[k] > 0.5f && (k == 0 || site.zAtTick[k - 1] <= 0.5f)) {
            std::size_t end = k;
            while (end + 1 < site.zAtTick.size() && site.zAtTick[end + 1] > 0.5f) {
                ++end;
            }
            appendf(timeline, "%s[%.6f, %.6f]", timeline.empty() ? "" : ", ",
                    std::max(0.0, (static_cast<double>(k) - 0.5) * c.dtS), (static_cast<double>(end) + 0.5) * c.dtS);
        }
    }
    if (!timeline.empty()) {
        out += "[audio]\ntimeline = [" + timeline + "]\nrender = \"ideal\"\n";
    }
    if (s.plant == sim::PlantModel::Mujoco) {
        out += "[plant]\nmodel = \"mujoco\"\n";
    }
    if (s.imperfections.any()) {
        // The values this site drew (its robust margin follows from them); the noise itself is
        // drawn from the trial's seed.
        const sim::TrialImperfections im = sim::drawImperfections(s.imperfections, seed);
        appendf(out,
                "[imperfections]\nodom_position_sigma_m = %.17g\nodom_heading_sigma_rad = %.17g\n"
                "odom_speed_sigma_mps = %.17g\nodom_latency_s = %.17g\n",
                im.positionSigmaM, im.headingSigmaRad, im.speedSigmaMps, im.latencyS);
        if (s.plant == sim::PlantModel::Mujoco) {
            appendf(out, "actuator_lag_s = %.17g\n", im.lagS);
        }
    }
    if (!s.robust.enabled) {
        out += "[robust]\nenabled = false\n";
    }
    return out;
}

namespace {

/// Linear interpolation between order statistics (numpy's default): q = 0.5 is the median.
double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return 0.0;
    }
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// What aggregation needs of a site (sites are not kept: z per tick is large).
struct SiteInfo {
    std::uint64_t seed = 0;
    SiteRisk risk = SiteRisk::Off;
    bool solvable = false;
    bool borderline = false;
    bool solvableWithMargin = false;
    double oracleLengthM = 0.0;
    double brakingM = 0.0;  ///< v0^2 / a_max
    int waypoints = 0;
    int interiorWalls = 0;
};

/// Progress on stderr, at most every 2 s, from whichever worker finishes a site.
class Progress {
public:
    Progress(long total, bool enabled) : total_(total), enabled_(enabled), begin_(Clock::now()) {}
    void siteDone() {
        const long done = done_.fetch_add(1) + 1;
        if (!enabled_) {
            return;
        }
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - begin_).count();
        long long last = lastMs_.load();
        if ((ms - last >= 2000 || done == total_) && lastMs_.compare_exchange_strong(last, ms)) {
            const double s = static_cast<double>(ms) / 1000.0;
            const double eta = s * static_cast<double>(total_ - done) / static_cast<double>(done);
            std::fprintf(stderr, "earshot-sweep sites: %ld/%ld sites, %.0f s elapsed, ETA %.0f s\n", done, total_, s,
                         eta);
        }
    }

private:
    using Clock = std::chrono::steady_clock;
    long total_;
    bool enabled_;
    Clock::time_point begin_;
    std::atomic<long> done_{0};
    std::atomic<long long> lastMs_{0};
};

}  // namespace

SitesReport runSites(const SitesOptions& options) {
    const std::size_t nc = options.controllers.size();
    const bool replay = !options.replaySeeds.empty();
    const auto count = replay ? options.replaySeeds.size() : static_cast<std::size_t>(options.sites);
    std::vector<sim::TrialMetrics> slots(count * nc);
    std::vector<SiteInfo> infos(count);
    Progress progress(static_cast<long>(count), options.progress);
    sim::runIndexed(count, options.jobs, [&](std::size_t t) {
        const std::uint64_t seed = replay ? options.replaySeeds[t] : sim::trialSeed(options.seed, t);
        const Site site = makeSite(options.site, seed);
        const sim::Scenario& s = site.scenario;
        infos[t] = {seed,
                    site.risk,
                    site.oracle.solvable,
                    site.borderline,
                    site.solvableWithMargin,
                    site.oracle.totalLengthM,
                    s.startVMps * s.startVMps / s.controller.aMax,
                    static_cast<int>(s.waypoints.size()),
                    site.interiorWalls};
        for (std::size_t c = 0; c < nc; ++c) {
            const auto& spec = sim::kControllers[static_cast<std::size_t>(options.controllers[c])];
            slots[t * nc + c] = sim::runTrial(s, s.obstacles, spec, site.zAtTick, {}, nullptr, seed);
        }
        progress.siteDone();
    });

    SitesReport report;
    report.controllers.resize(nc);
    std::vector<std::vector<double>> ratios(nc);
    std::vector<std::vector<double>> times(nc);
    std::vector<std::vector<FailedSite>> failures(nc);
    std::vector<std::vector<ViolatingSite>> violations(nc);
    std::vector<std::vector<double>> margins(nc);
    for (std::size_t t = 0; t < count; ++t) {  // site order: independent of the thread count
        const SiteInfo& site = infos[t];
        const bool staticRisk = site.risk != SiteRisk::Switching;
        ++report.sites;
        report.solvable += site.solvable ? 1 : 0;
        report.borderline += site.borderline ? 1 : 0;
        report.staticRiskSites += staticRisk ? 1 : 0;
        report.switchingRiskSites += staticRisk ? 0 : 1;
        report.interiorWallSites += site.interiorWalls > 0 ? 1 : 0;
        report.waypoints += site.waypoints;
        report.oracleLengthM += site.solvable ? site.oracleLengthM : 0.0;
        for (std::size_t c = 0; c < nc; ++c) {
            const sim::TrialMetrics& m = slots[t * nc + c];
            SiteControllerTotals& a = report.controllers[c];
            a.controller = options.controllers[c];
            if (replay) {
                const auto& spec = sim::kControllers[static_cast<std::size_t>(options.controllers[c])];
                std::printf(
                    "site %llu %-16s solvable %d oracle %.3f m success %d waypoints %d/%d path %.3f m time %.2f s "
                    "min_dist %.6f m inside %.4f s goal_dist %.3f m unreachable %d\n",
                    static_cast<unsigned long long>(site.seed), std::string(spec.name).c_str(), site.solvable ? 1 : 0,
                    site.oracleLengthM, m.success ? 1 : 0, m.waypointsReached, site.waypoints, m.pathLengthM,
                    m.completionTimeS, m.minSignedDistanceM, m.violationTimeS, m.finalGoalDistanceM,
                    m.unreachable ? 1 : 0);
            }
            ++a.sites;
            a.contactSites += m.contacts > 0 ? 1 : 0;
            a.contacts += m.contacts;
            if (m.contactDepthMaxM > a.contactDepthMaxM) {
                a.contactDepthMaxM = m.contactDepthMaxM;
                a.contactDepthSeed = site.seed;
            }
            margins[c].push_back(m.robustMarginM);
            a.robustMarginMaxM = std::max(a.robustMarginMaxM, m.robustMarginM);
            const bool violating = m.violationTimeS > 0.0;
            (staticRisk ? a.violatingStatic : a.violatingSwitching) += violating ? 1 : 0;
            if (violating) {
                violations[c].push_back({site.seed, !staticRisk, m.minSignedDistanceM});
            }
            if (m.minSignedDistanceM < a.minSignedDistanceM) {
                a.minSignedDistanceM = m.minSignedDistanceM;
                a.minSignedDistanceSeed = site.seed;
            }
            if (site.solvable) {
                ++a.solvable;
                a.solvableWalled += site.interiorWalls > 0 ? 1 : 0;
                const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
                const bool marginApplies = spec.beyondPaper && spec.mode != earshot::safety::BarrierMode::Nominal;
                const bool forRobot = !marginApplies || site.solvableWithMargin;
                a.solvableWithMargin += forRobot ? 1 : 0;
                a.successesWithMargin += forRobot && m.success ? 1 : 0;
                if (m.success) {
                    ++a.successes;
                    a.successesWalled += site.interiorWalls > 0 ? 1 : 0;
                    ratios[c].push_back((m.pathLengthM - site.brakingM) / site.oracleLengthM);
                    times[c].push_back(m.completionTimeS);
                } else {
                    failures[c].push_back({site.seed, m.finalGoalDistanceM, m.waypointsReached, site.waypoints});
                }
            } else if (site.borderline) {
                continue;  // neither class: no success or unreachable figure applies
            } else if (violating) {
                ++a.unsolvableViolation;
            } else if (m.success) {
                ++a.unsolvableReached;
            } else if (m.unreachable && m.unreachableAtS <= kUnreachableByS) {
                ++a.unsolvableUnreachable30;
            } else if (m.unreachable) {
                ++a.unsolvableUnreachableLater;
            } else {
                ++a.unsolvableTimeLimit;
            }
        }
    }
    for (std::size_t c = 0; c < nc; ++c) {
        SiteControllerTotals& a = report.controllers[c];
        a.controller = options.controllers[c];
        a.pathRatioMedian = quantile(ratios[c], 0.5);
        a.pathRatioP90 = quantile(ratios[c], 0.9);
        a.timeToGoalMedianS = quantile(times[c], 0.5);
        a.robustMarginMedianM = quantile(margins[c], 0.5);
        auto& f = failures[c];
        std::stable_sort(f.begin(), f.end(), [](const FailedSite& x, const FailedSite& y) {
            return x.finalGoalDistanceM > y.finalGoalDistanceM;
        });
        const auto keep = static_cast<std::size_t>(std::max(0, options.worstFailures));
        f.resize(std::min(f.size(), keep));
        a.worstFailures = f;
        auto& v = violations[c];  // static-risk sites first, each group deepest first
        std::stable_sort(v.begin(), v.end(), [](const ViolatingSite& x, const ViolatingSite& y) {
            return x.switchingRisk != y.switchingRisk ? !x.switchingRisk : x.minSignedDistanceM < y.minSignedDistanceM;
        });
        std::size_t kept[2] = {0, 0};
        for (const ViolatingSite& one : v) {
            if (kept[one.switchingRisk ? 1 : 0]++ < keep) {
                a.worstViolations.push_back(one);
            }
        }
    }
    return report;
}

std::string sitesJson(const SitesOptions& o, const SitesReport& r) {
    using sim::json::Json;
    Json doc;
    doc["sites"] = r.sites;
    doc["seed"] = o.seed;
    doc["oracle"] = Json{{"cell_m", o.site.cellM}, {"clearance_m", o.site.clearanceM}};
    doc["plant"] = o.site.plant == sim::PlantModel::Mujoco ? "mujoco" : "unicycle";
    doc["imperfect"] = o.site.imperfect;
    doc["robust"] = o.site.robust;
    doc["solvable"] = r.solvable;
    doc["unsolvable"] = r.sites - r.solvable - r.borderline;
    doc["borderline"] = r.borderline;
    doc["static_risk_sites"] = r.staticRiskSites;
    doc["switching_risk_sites"] = r.switchingRiskSites;
    doc["interior_wall_sites"] = r.interiorWallSites;
    doc["waypoints"] = r.waypoints;
    doc["oracle_length_m"] = sim::json::rounded(r.oracleLengthM, 9);
    Json& controllers = doc["controllers"] = Json::array();
    for (const auto& a : r.controllers) {
        Json failed = Json::array();
        for (const auto& f : a.worstFailures) {
            failed.push_back(Json{{"seed", f.seed},
                                  {"final_goal_distance_m", sim::json::rounded(f.finalGoalDistanceM, 9)},
                                  {"waypoints_reached", f.waypointsReached},
                                  {"waypoints", f.waypoints}});
        }
        Json violating = Json::array();
        for (const auto& v : a.worstViolations) {
            violating.push_back(Json{{"seed", v.seed},
                                     {"risk", v.switchingRisk ? "switching" : "static"},
                                     {"min_signed_distance_m", sim::json::rounded(v.minSignedDistanceM, 9)}});
        }
        controllers.push_back(
            Json{{"name", std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name)},
                 {"sites", a.sites},
                 {"solvable", a.solvable},
                 {"successes", a.successes},
                 {"solvable_with_interior_walls", a.solvableWalled},
                 {"solvable_with_margin", a.solvableWithMargin},
                 {"successes_with_margin", a.successesWithMargin},
                 {"successes_with_interior_walls", a.successesWalled},
                 {"path_ratio_median", sim::json::rounded(a.pathRatioMedian, 9)},
                 {"path_ratio_p90", sim::json::rounded(a.pathRatioP90, 9)},
                 {"time_to_goal_median_s", sim::json::rounded(a.timeToGoalMedianS, 9)},
                 {"violating_static", a.violatingStatic},
                 {"violating_switching", a.violatingSwitching},
                 {"min_signed_distance_m", sim::json::rounded(a.minSignedDistanceM, 9)},
                 {"min_signed_distance_seed", a.minSignedDistanceSeed},
                 {"unsolvable_ends", Json{{"violation", a.unsolvableViolation},
                                          {"reached", a.unsolvableReached},
                                          {"unreachable_within_30s", a.unsolvableUnreachable30},
                                          {"unreachable_later", a.unsolvableUnreachableLater},
                                          {"time_limit", a.unsolvableTimeLimit}}},
                 {"contact_sites", a.contactSites},
                 {"contacts", a.contacts},
                 {"contact_depth_max_m", sim::json::rounded(a.contactDepthMaxM, 9)},
                 {"contact_depth_seed", a.contactDepthSeed},
                 {"robust_margin_median_m", sim::json::rounded(a.robustMarginMedianM, 9)},
                 {"robust_margin_max_m", sim::json::rounded(a.robustMarginMaxM, 9)},
                 {"worst_failures", failed},
                 {"worst_violations", violating}});
    }
    return sim::json::text(doc);
}

namespace {

double pct(long n, long d) { return d > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(d) : 0.0; }

/// The safety gate: no barrier controller inside a physical radius on a static-risk site, no
/// -plus controller on any site (the paper's instant inflation may enter one under switching).
bool breaksGate(const SiteControllerTotals& a) {
    const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
    const bool barrier = spec.mode != earshot::safety::BarrierMode::Nominal;
    return (barrier && a.violatingStatic > 0) || (spec.beyondPaper && (a.violatingSwitching > 0 || a.contacts > 0));
}

}  // namespace

int sitesMain(int argc, char** argv) {
    CLI::App app{
        "The sites sweep: random sites over what users set (dt, gains, v_des, a_max, omega_max, ellipse aspect, "
        "start speed and heading, 1-5 waypoints, 1-16 obstacles with clusters, 0-2 interior walls with doorways, "
        "static or switching risk), each judged solvable or not by a grid search at the full margins plus a "
        "clearance. Progress on stderr. Exit 1 if a barrier controller entered a physical radius on a "
        "static-risk site or a -plus controller on any site.",
        "earshot-sweep sites"};
    SitesOptions options;
    std::string controllers = "barrier";
    std::string jsonPath;
    std::string risk = "mixed";
    app.add_option("--sites", options.sites, "random sites (site i uses trialSeed(seed, i))")
        ->check(CLI::Range(1L, 100000000L));
    app.add_option("--seed", options.seed, "study seed");
    app.add_option("--jobs,-j", options.jobs, "worker threads (0: all cores)")->check(CLI::Range(0, 64));
    app.add_option("--controllers", controllers, "'barrier' (all but nominal), 'all' or names, comma-separated");
    app.add_option("--risk", risk,
                   "audio risk per site: mixed (a third each of off, on, switching), off, on, switching")
        ->check(CLI::IsMember({"mixed", "off", "on", "switching"}));
    app.add_option("--max-interior-walls", options.site.maxInteriorWalls, "interior walls per site: 0..N")
        ->check(CLI::Range(0, 2));
    app.add_option("--cell", options.site.cellM, "oracle cell size [m]")->check(CLI::Range(0.005, 0.5));
    app.add_option("--clearance", options.site.clearanceM, "oracle clearance beyond the full margins [m]")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--worst", options.worstFailures, "failing solvable site seeds listed per controller")
        ->check(CLI::Range(0, 1000));
    app.add_option("--replay", options.replaySeeds, "run only these site seeds (printed per site)");
    std::uint64_t dumpSeed = 0;
    auto* dump = app.add_option("--dump-toml", dumpSeed,
                                "print the site of this seed as a scenario TOML (for earshot-sim run) and exit");
    app.add_flag("!--no-progress", options.progress, "no progress lines on stderr");
    std::string plant = "unicycle";
    app.add_option("--plant", plant, "the robot: unicycle (exact, ideal) or mujoco (differential drive in MuJoCo)")
        ->check(CLI::IsMember({"unicycle", "mujoco"}));
    app.add_flag("--imperfect", options.site.imperfect,
                 "draw odometry noise (<= 2 cm, 1 deg, 0.05 m/s), latency (0-50 ms) and drive lag (0-150 ms) per site");
    app.add_flag("!--no-robust", options.site.robust, "without the -plus controllers' robust margin and estimate");
    app.add_option("--json", jsonPath, "also write the totals as JSON (temp file, then rename)");
    if (const auto exit = sim::parseCommandLine(app, argc, argv)) {
        return *exit;
    }
    options.site.plant = plant == "mujoco" ? sim::PlantModel::Mujoco : sim::PlantModel::Unicycle;
#ifndef EARSHOT_HAVE_MUJOCO
    if (options.site.plant == sim::PlantModel::Mujoco) {
        return sim::commandFailure(app.get_name(), "--plant mujoco: this build has no MuJoCo (libmujoco-dev)");
    }
#endif
    options.site.risk = risk == "off"         ? SiteOptions::Risk::Off
                        : risk == "on"        ? SiteOptions::Risk::On
                        : risk == "switching" ? SiteOptions::Risk::Switching
                                              : SiteOptions::Risk::Mixed;
    if (dump->count() > 0) {
        const std::string text = siteToml(makeSite(options.site, dumpSeed), dumpSeed);
        std::fputs(text.c_str(), stdout);
        return 0;
    }
    if (!options.replaySeeds.empty()) {
        options.sites = static_cast<long>(options.replaySeeds.size());
    }
    std::string controllerError;
    if (!sim::parseControllers(controllers, options.controllers, controllerError)) {
        return sim::commandFailure(app.get_name(), "--controllers: " + controllerError);
    }
    if (!jsonPath.empty()) {  // fail before the run, not after it
        const hal::host::AtomicFile probe(jsonPath);
        if (!probe.ok()) {
            return sim::commandFailure(app.get_name(), jsonPath + ": cannot create output file");
        }
    }
    const SitesReport r = runSites(options);
    std::printf(
        "sites: %ld (seed %llu), %ld solvable, %ld unsolvable, %ld borderline (oracle: cell %.3f m, clearance %.3f m); "
        "%ld static-risk, %ld switching-risk, %ld with interior walls, %ld waypoints\n",
        r.sites, static_cast<unsigned long long>(options.seed), r.solvable, r.sites - r.solvable - r.borderline,
        r.borderline, options.site.cellM, options.site.clearanceM, r.staticRiskSites, r.switchingRiskSites,
        r.interiorWallSites, r.waypoints);
    std::printf("%-16s %9s %9s %10s %10s %11s %11s %10s %11s %11s %11s\n", "controller", "solvable", "success%",
                "walled%", "open%", "ratio_med", "ratio_p90", "t_med_s", "viol_static", "viol_switch", "min_dist_m");
    bool unsafe = false;
    for (const auto& a : r.controllers) {
        const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
        std::printf("%-16s %9ld %9.2f %10.2f %10.2f %11.3f %11.3f %10.2f %11ld %11ld %11.6f\n",
                    std::string(spec.name).c_str(), a.solvable, pct(a.successes, a.solvable),
                    pct(a.successesWalled, a.solvableWalled),
                    pct(a.successes - a.successesWalled, a.solvable - a.solvableWalled), a.pathRatioMedian,
                    a.pathRatioP90, a.timeToGoalMedianS, a.violatingStatic, a.violatingSwitching, a.minSignedDistanceM);
        unsafe = unsafe || breaksGate(a);
    }
    if (options.site.plant == sim::PlantModel::Mujoco || options.site.imperfect) {
        std::printf("%-16s %13s %9s %15s %17s %15s %17s %17s\n", "controller", "contact_sites", "contacts",
                    "max_depth_m", "margin_median_m", "margin_max_m", "solvable_w_margin", "success%_w_margin");
        for (const auto& a : r.controllers) {
            std::printf("%-16s %13ld %9ld %15.6f %17.4f %15.4f %17ld %17.2f\n",
                        std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name).c_str(),
                        a.contactSites, a.contacts, a.contactDepthMaxM, a.robustMarginMedianM, a.robustMarginMaxM,
                        a.solvableWithMargin, pct(a.successesWithMargin, a.solvableWithMargin));
        }
    }
    std::printf("unsolvable sites ended as:\n%-16s %11s %9s %14s %14s %11s\n", "controller", "violation", "reached",
                "unreach<=30s", "unreach_later", "time_limit");
    for (const auto& a : r.controllers) {
        std::printf("%-16s %11ld %9ld %14ld %14ld %11ld\n",
                    std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name).c_str(),
                    a.unsolvableViolation, a.unsolvableReached, a.unsolvableUnreachable30, a.unsolvableUnreachableLater,
                    a.unsolvableTimeLimit);
    }
    for (const auto& a : r.controllers) {
        if (a.worstFailures.empty()) {
            continue;
        }
        std::printf("%s: solvable sites not reached (largest final goal distance first; --replay SEED):",
                    std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name).c_str());
        for (const auto& f : a.worstFailures) {
            std::printf(" %llu (%.2f m, %d/%d)", static_cast<unsigned long long>(f.seed), f.finalGoalDistanceM,
                        f.waypointsReached, f.waypoints);
        }
        std::printf("\n");
    }
    for (const auto& a : r.controllers) {
        if (a.worstViolations.empty()) {
            continue;
        }
        std::printf("%s: sites inside a physical radius (static risk, then switching; deepest first):",
                    std::string(sim::kControllers[static_cast<std::size_t>(a.controller)].name).c_str());
        for (const auto& v : a.worstViolations) {
            std::printf(" %llu (%s, %.3f m)", static_cast<unsigned long long>(v.seed),
                        v.switchingRisk ? "switching" : "static", v.minSignedDistanceM);
        }
        std::printf("\n");
    }
    if (!jsonPath.empty()) {
        std::string error;
        if (!hal::host::writeFileAtomic(jsonPath, sitesJson(options, r), error)) {
            return sim::commandFailure(app.get_name(), error);
        }
    }
    if (unsafe) {
        for (const auto& a : r.controllers) {
            const auto& spec = sim::kControllers[static_cast<std::size_t>(a.controller)];
            if (breaksGate(a)) {
                std::fprintf(stderr,
                             "earshot-sweep sites: %s entered a physical radius on %ld static-risk and %ld "
                             "switching-risk sites (worst %.6f m, site seed %llu)\n",
                             std::string(spec.name).c_str(), a.violatingStatic, a.violatingSwitching,
                             a.minSignedDistanceM, static_cast<unsigned long long>(a.minSignedDistanceSeed));
            }
        }
        return 1;
    }
    return 0;
}

}  // namespace sweep
