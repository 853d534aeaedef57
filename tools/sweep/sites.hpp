// SPDX-License-Identifier: MIT
#pragma once
// The sites sweep (`earshot-sweep sites`, docs/reliability.md): random sites drawn over what a
// user may set (controller parameters, start state, waypoints, obstacles with clusters, interior
// walls with doorways, static or switching audio risk), each judged by an independent grid
// oracle (sim::GridOracle) for whether a route exists at the full margins plus a clearance, then
// driven by every selected controller through sim::runTrial. Deterministic in (seed, index);
// results are summed in site order, so any thread count gives the same figures.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/grid_oracle.hpp"
#include "sim/scenario.hpp"

namespace sweep {

enum class SiteRisk { Off, On, Switching };

struct SiteOptions {
    enum class Risk { Mixed, Off, On, Switching } risk = Risk::Mixed;  ///< Mixed: a third each
    int maxInteriorWalls = 2;                           ///< 0..2 walls across the room, each with one doorway
    double clearanceM = 0.05;                           ///< the oracle's planning clearance
    double cellM = 0.05;                                ///< the oracle's cell size
    double meanRiskPhaseS = 4.0;                        ///< switching risk: mean length of the ON / OFF phases
    sim::PlantModel plant = sim::PlantModel::Unicycle;  ///< the robot: exact unicycle or MuJoCo
    /// Imperfect robot: odometry noise up to 2 cm / 1 deg / 0.05 m/s, latency 0-50 ms and drive
    /// lag 0-150 ms, drawn per site ([imperfections] ranges).
    bool imperfect = false;
    bool robust = true;  ///< the -plus controllers' robust margin and estimate ([robust] enabled)
};

/// One random site as an in-memory scenario (audio none: the risk comes as z per tick).
struct Site {
    sim::Scenario scenario;
    std::vector<float> zAtTick;
    SiteRisk risk = SiteRisk::Off;
    sim::GridSolution oracle;
    /// Unsolvable at the oracle's clearance but solvable with none: a passage in the band the
    /// grid cannot decide (its error is a cell). Counted apart, in neither class.
    bool borderline = false;
    int interiorWalls = 0;
    /// The -plus controllers' robust margin on this site (0 for an ideal robot), and whether
    /// the site is solvable for a robot grown by it (the oracle at the same clearance).
    double robustMarginM = 0.0;
    bool solvableWithMargin = false;
};

/// Deterministic in (options, seed). Start and waypoints are outside r + d_base + 0.1 m of every
/// obstacle and at least wall clearance + 0.1 m from every wall; consecutive points (start
/// included) are at least 1 m apart. So is the straight stop from the start state (v0^2 / (2
/// a_max) along the heading): a collision is never inevitable. Time limit max(60 s, 3 L / v_des + 20 s), L the oracle's
/// route length (straight-line distance for legs without a route), at most 3600 s.
[[nodiscard]] Site makeSite(const SiteOptions& options, std::uint64_t seed);

/// The site as a scenario TOML for `earshot-sim run` (walls, start speed, [controller] values;
/// a risk as an ideal [audio] timeline that reproduces z per tick).
[[nodiscard]] std::string siteToml(const Site& site, std::uint64_t seed);

/// A solvable site a controller did not finish, to replay.
struct FailedSite {
    std::uint64_t seed = 0;
    double finalGoalDistanceM = 0.0;
    int waypointsReached = 0;
    int waypoints = 0;
};

/// A site where a controller entered a physical radius, to replay.
struct ViolatingSite {
    std::uint64_t seed = 0;
    bool switchingRisk = false;
    double minSignedDistanceM = 0.0;
};

struct SiteControllerTotals {
    int controller = 0;  ///< index into sim::kControllers
    long sites = 0;
    long solvable = 0;
    long successes = 0;       ///< solvable sites reached
    long solvableWalled = 0;  ///< of those solvable, the sites with interior walls
    long successesWalled = 0;
    long solvableWithMargin = 0;  ///< solvable sites that stay solvable for the robot grown by its margin
    long successesWithMargin = 0;
    double pathRatioMedian = 0.0;  ///< (path - v0^2 / a_max) / oracle length, successful solvable sites
    double pathRatioP90 = 0.0;
    double timeToGoalMedianS = 0.0;
    long violatingStatic = 0;  ///< trials with time inside a physical radius, static-risk sites
    long violatingSwitching = 0;
    double minSignedDistanceM = 1e300;
    std::uint64_t minSignedDistanceSeed = 0;
    // How the unsolvable sites ended (one each, in this order of precedence):
    long unsolvableViolation = 0;      ///< time inside a physical radius
    long unsolvableReached = 0;        ///< reached anyway (e.g. margins below full under low risk)
    long unsolvableUnreachable30 = 0;  ///< declared unreachable within 30 s
    long unsolvableUnreachableLater = 0;
    long unsolvableTimeLimit = 0;  ///< ran to the time limit, never declared unreachable
    // Physical contacts (MuJoCo plant), over all sites.
    long contactSites = 0;
    long contacts = 0;
    double contactDepthMaxM = 0.0;
    std::uint64_t contactDepthSeed = 0;
    double robustMarginMedianM = 0.0;
    double robustMarginMaxM = 0.0;
    std::vector<FailedSite> worstFailures;       ///< largest final goal distance first
    std::vector<ViolatingSite> worstViolations;  ///< static-risk sites, then switching; deepest first in each
};

struct SitesReport {
    long sites = 0;
    long solvable = 0;
    long borderline = 0;  ///< neither solvable nor unsolvable (Site::borderline)
    long staticRiskSites = 0;
    long switchingRiskSites = 0;
    long interiorWallSites = 0;
    long waypoints = 0;          ///< summed over sites
    double oracleLengthM = 0.0;  ///< summed over solvable sites
    std::vector<SiteControllerTotals> controllers;
};

struct SitesOptions {
    long sites = 1000;
    std::uint64_t seed = 1;
    int jobs = 0;                  ///< 0: hardware concurrency
    std::vector<int> controllers;  ///< indices into sim::kControllers
    SiteOptions site;
    std::vector<std::uint64_t> replaySeeds;  ///< non-empty: run exactly these site seeds
    int worstFailures = 5;                   ///< failing, and violating per risk kind, seeds kept per controller
    bool progress = true;                    ///< progress lines on stderr
};

[[nodiscard]] SitesReport runSites(const SitesOptions& options);

/// The report as JSON (what --json writes).
[[nodiscard]] std::string sitesJson(const SitesOptions& options, const SitesReport& report);

/// `earshot-sweep sites` command line (argv[0] = "sites"); returns the exit code (1: a barrier
/// controller entered a physical radius on a static-risk site or a -plus controller on any
/// site, 2: bad usage or output file).
int sitesMain(int argc, char** argv);

}  // namespace sweep
