// SPDX-License-Identifier: MIT
// The sites sweep (tools/sweep/sites.hpp): sites are deterministic and inside the documented
// parameter space, a dumped site reads back as the same scenario with the same risk per tick,
// and a small run of `earshot-sweep sites` writes JSON whose figures add up and do not depend on
// the thread count.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim/controllers.hpp"
#include "sim/json.hpp"
#include "sim/loop_config.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/rng.hpp"
#include "sim/trial.hpp"
#include "sites.hpp"

namespace {

double segmentDistance(sim::Point p, const sim::Wall& w) {
    const double dx = w.to.x - w.from.x;
    const double dy = w.to.y - w.from.y;
    const double t =
        std::fmax(0.0, std::fmin(1.0, ((p.x - w.from.x) * dx + (p.y - w.from.y) * dy) / (dx * dx + dy * dy)));
    return std::hypot(p.x - (w.from.x + t * dx), p.y - (w.from.y + t * dy));
}

int runMain(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) {
        argv.push_back(a.data());
    }
    return sweep::sitesMain(static_cast<int>(argv.size()), argv.data());
}

// Optimised builds draw 300 sites; Debug and sanitizer builds 100 of the same (same assertions).
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kSites = 300;
#else
constexpr int kSites = 100;
#endif

}  // namespace

TEST_CASE("sites: deterministic in the seed and inside the documented parameter space") {
    const sweep::SiteOptions options;
    CHECK(sweep::siteToml(sweep::makeSite(options, 42), 42) == sweep::siteToml(sweep::makeSite(options, 42), 42));
    CHECK(sweep::siteToml(sweep::makeSite(options, 42), 42) != sweep::siteToml(sweep::makeSite(options, 43), 43));
    int risks[3] = {0, 0, 0};
    int withWalls = 0;
    int unsolvable = 0;
    for (std::uint64_t i = 0; i < kSites; ++i) {
        const std::uint64_t seed = sim::trialSeed(9, i);
        const sweep::Site site = sweep::makeSite(options, seed);
        const sim::Scenario& s = site.scenario;
        const auto& c = s.controller;
        CAPTURE(seed);
        CHECK((s.arenaWidthM >= 5.0 && s.arenaWidthM <= 12.0 && s.arenaHeightM >= 5.0 && s.arenaHeightM <= 12.0));
        CHECK((c.dtS >= 0.02 && c.dtS <= 0.2 && c.c1 >= 1.0 && c.c1 <= 5.0 && c.c2 >= 0.5 && c.c2 <= 3.0));
        CHECK((c.k1 >= 0.5 && c.k1 <= 2.0 && c.k2 >= 0.5 && c.k2 <= 2.0 && c.vDesMps >= 0.3 && c.vDesMps <= 1.2));
        CHECK((c.aMax >= 1.0 && c.aMax <= 4.0 && c.omegaMax >= 0.5 && c.omegaMax <= 2.0));
        CHECK((c.aspect >= 1.2 && c.aspect <= 2.5));
        CHECK((s.startVMps >= 0.0 && s.startVMps <= 1.5 * c.vDesMps));
        CHECK((s.waypoints.size() >= 1 && s.waypoints.size() <= 5));
        CHECK((s.obstacles.size() >= 1 && s.obstacles.size() <= 16));
        CHECK(s.walls.size() == 4 + 2 * static_cast<std::size_t>(site.interiorWalls));
        CHECK(s.walls.size() <= 8);
        std::vector<sim::Point> route{{s.startX, s.startY}};
        route.insert(route.end(), s.waypoints.begin(), s.waypoints.end());
        for (std::size_t k = 0; k < route.size(); ++k) {
            if (k > 0) {
                CHECK(std::hypot(route[k].x - route[k - 1].x, route[k].y - route[k - 1].y) >= 1.0);
            }
            for (const auto& w : s.walls) {
                CHECK(segmentDistance(route[k], w) >= c.wallClearanceM + 0.1);
            }
            for (const auto& o : s.obstacles) {
                CHECK(std::hypot(route[k].x - o.center.x, route[k].y - o.center.y) >= o.radiusM + o.dBaseM + 0.1);
            }
        }
        for (const auto& o : s.obstacles) {
            CHECK((o.radiusM >= 0.1 && o.radiusM <= 0.8 && o.dBaseM >= 0.0 && o.dBaseM <= 0.3));
        }
        for (std::size_t k = 4; k < s.walls.size(); k += 2) {  // a doorway of 0.8..2 m between the two segments
            const double door =
                std::hypot(s.walls[k + 1].from.x - s.walls[k].to.x, s.walls[k + 1].from.y - s.walls[k].to.y);
            CHECK((door >= 0.8 && door <= 2.0));
        }
        REQUIRE(site.oracle.legs.size() == s.waypoints.size());
        const double limit = std::fmax(60.0, 3.0 * site.oracle.totalLengthM / c.vDesMps + 20.0);
        if (site.oracle.solvable) {
            CHECK(s.timeLimitS == doctest::Approx(std::fmin(3600.0, std::ceil(limit))));
        }
        CHECK(site.zAtTick.size() == static_cast<std::size_t>(sim::tickBudget(s)) + 1);
        int ones = 0;
        for (const float z : site.zAtTick) {
            ones += z > 0.5f ? 1 : 0;
        }
        const int n = static_cast<int>(site.zAtTick.size());
        if (site.risk == sweep::SiteRisk::Off) {
            CHECK(ones == 0);
        } else if (site.risk == sweep::SiteRisk::On) {
            CHECK(ones == n);
        }
        ++risks[static_cast<int>(site.risk)];
        withWalls += site.interiorWalls > 0 ? 1 : 0;
        unsolvable += site.oracle.solvable ? 0 : 1;
    }
    // Every kind of site occurs often.
    for (const int r : risks) {
        CHECK(r > kSites / 5);
    }
    CHECK(withWalls > kSites / 2);
    CHECK(unsolvable > kSites / 30);
    CHECK(unsolvable < kSites / 2);
}

TEST_CASE("sites: --dump-toml reads back as the same scenario, risk per tick and trial") {
    const sweep::SiteOptions options;
    int checked[3] = {0, 0, 0};
    for (std::uint64_t i = 0; i < 60 && (checked[0] == 0 || checked[1] == 0 || checked[2] == 0); ++i) {
        const std::uint64_t seed = sim::trialSeed(5, i);
        const sweep::Site site = sweep::makeSite(options, seed);
        if (checked[static_cast<int>(site.risk)] > 0) {
            continue;
        }
        ++checked[static_cast<int>(site.risk)];
        CAPTURE(seed);
        sim::Scenario read;
        std::string error;
        REQUIRE_MESSAGE(sim::parseScenario(sweep::siteToml(site, seed), "site.toml", read, error), error);
        const sim::Scenario& s = site.scenario;
        CHECK(read.arenaWidthM == s.arenaWidthM);
        REQUIRE(read.walls.size() == s.walls.size());
        for (std::size_t k = 0; k < s.walls.size(); ++k) {
            CHECK((read.walls[k].from.x == s.walls[k].from.x && read.walls[k].to.y == s.walls[k].to.y));
        }
        REQUIRE(read.obstacles.size() == s.obstacles.size());
        REQUIRE(read.waypoints.size() == s.waypoints.size());
        CHECK(read.startVMps == s.startVMps);
        CHECK(read.timeLimitS == s.timeLimitS);
        CHECK(read.controller.dtS == s.controller.dtS);
        CHECK(read.controller.aspect == s.controller.aspect);
        CHECK(read.controller.omegaMax == s.controller.omegaMax);
        CHECK(read.perturbationFactor == 0.0);
        sim::RiskTimeline risk;
        REQUIRE(sim::buildRiskTimeline(read, sim::DetectorKind::Paper, sim::tickBudget(read), sim::periodUs(read), "",
                                       risk, error));
        CHECK(risk.zAtTick == site.zAtTick);
        const auto& spec = sim::kControllers[static_cast<std::size_t>(sim::findController("elliptical-plus"))];
        const sim::TrialMetrics a = sim::runTrial(s, s.obstacles, spec, site.zAtTick, {}, nullptr);
        const sim::TrialMetrics b = sim::runTrial(read, read.obstacles, spec, risk.zAtTick, {}, nullptr);
        CHECK(a.pathLengthM == b.pathLengthM);
        CHECK(a.minSignedDistanceM == b.minSignedDistanceM);
        CHECK(a.success == b.success);
    }
    CHECK((checked[0] == 1 && checked[1] == 1 && checked[2] == 1));
}

TEST_CASE("sites: --dump-toml of an imperfect site keeps the robust margin the site drew") {
    sweep::SiteOptions options;
    options.imperfect = true;
#ifdef EARSHOT_HAVE_MUJOCO
    options.plant = sim::PlantModel::Mujoco;  // the drive lag too
#endif
    const auto plus = static_cast<std::size_t>(sim::findController("circular-plus"));
    for (std::uint64_t i = 0; i < 5; ++i) {
        const std::uint64_t seed = sim::trialSeed(9, i);
        CAPTURE(seed);
        const sweep::Site site = sweep::makeSite(options, seed);
        sim::Scenario read;
        std::string error;
        REQUIRE_MESSAGE(sim::parseScenario(sweep::siteToml(site, seed), "site.toml", read, error), error);
        // Fixed values, not ranges: any trial of the dumped site has the site's margin.
        const sim::TrialImperfections trial = sim::drawImperfections(read.imperfections, seed + 1);
        CHECK(static_cast<double>(sim::robustMarginOf(read, sim::kControllers[plus], &trial).total) ==
              doctest::Approx(site.robustMarginM).epsilon(1e-12));
        CHECK(read.imperfections.positionSigmaM.lo == read.imperfections.positionSigmaM.hi);
        CHECK(site.robustMarginM > 0.0);
    }
}

TEST_CASE("sites: a small run writes JSON that adds up, the same on 1 and 2 threads") {
    sweep::SitesOptions o;
    o.sites = 40;
    o.seed = 3;
    o.controllers = {sim::findController("elliptical"),
                     sim::findController("circular-plus")};  // kControllers order, as parsed
    o.progress = false;
    o.jobs = 1;
    const sweep::SitesReport serial = sweep::runSites(o);
    o.jobs = 2;
    const sweep::SitesReport parallel = sweep::runSites(o);
    CHECK(sweep::sitesJson(o, serial) == sweep::sitesJson(o, parallel));

    const auto dir = std::filesystem::temp_directory_path() / ("earshot-sites-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "sites.json").string();
    const int exit = runMain({"sites", "--sites", "40", "--seed", "3", "--jobs", "2", "--controllers",
                              "circular-plus,elliptical", "--no-progress", "--json", path});
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    in.close();
    std::filesystem::remove_all(dir);
    CHECK(text.str() == sweep::sitesJson(o, serial));

    sim::json::Json doc;
    std::string error;
    REQUIRE_MESSAGE(sim::json::parse(text.str(), doc, error), error);
    const long sites = doc["sites"].get<long>();
    const long solvable = doc["solvable"].get<long>();
    CHECK(sites == 40);
    const long borderline = doc["borderline"].get<long>();
    CHECK(solvable + doc["unsolvable"].get<long>() + borderline == sites);
    CHECK(doc["static_risk_sites"].get<long>() + doc["switching_risk_sites"].get<long>() == sites);
    CHECK(solvable > 0);
    bool gate = false;
    REQUIRE(doc["controllers"].size() == 2);
    for (const auto& c : doc["controllers"]) {
        CHECK(c["sites"].get<long>() == sites);
        CHECK(c["solvable"].get<long>() == solvable);
        const long successes = c["successes"].get<long>();
        CHECK((successes >= 0 && successes <= solvable));
        const long walled = c["solvable_with_interior_walls"].get<long>();
        CHECK((walled >= 0 && walled <= solvable));
        CHECK((c["successes_with_interior_walls"].get<long>() >= 0 &&
               c["successes_with_interior_walls"].get<long>() <= std::min(walled, successes)));
        const auto& ends = c["unsolvable_ends"];
        long ended = 0;
        for (const auto& [key, n] : ends.items()) {
            ended += n.get<long>();
        }
        CHECK(ended == sites - solvable - borderline);
        CHECK(c["violating_static"].get<long>() <= doc["static_risk_sites"].get<long>());
        CHECK(c["violating_switching"].get<long>() <= doc["switching_risk_sites"].get<long>());
        const double median = c["path_ratio_median"].get<double>();
        const double p90 = c["path_ratio_p90"].get<double>();
        if (successes > 0) {
            // Shorter than the oracle only by its grid error, the 0.25 m reach tolerance per
            // waypoint and margins below full under a low risk.
            CHECK(median > 0.8);
            CHECK(p90 >= median);
            CHECK(c["time_to_goal_median_s"].get<double>() > 0.0);
        }
        CHECK(static_cast<long>(c["worst_failures"].size()) == std::min(5L, solvable - successes));
        CHECK(static_cast<long>(c["worst_violations"].size()) ==
              std::min(5L, c["violating_static"].get<long>()) + std::min(5L, c["violating_switching"].get<long>()));
        const bool plus = c["name"].get<std::string>() == "circular-plus";
        gate = gate || c["violating_static"].get<long>() > 0 || (plus && c["violating_switching"].get<long>() > 0);
    }
    CHECK(exit == (gate ? 1 : 0));
}

TEST_CASE("sites: bad usage exits 2 and writes nothing") {
    CHECK(runMain({"sites", "--sites", "0"}) == 2);
    CHECK(runMain({"sites", "--risk", "maybe"}) == 2);
    CHECK(runMain({"sites", "--controllers", "bogus"}) == 2);
    CHECK(runMain({"sites", "--sites", "2", "--json", "/nonexistent/dir/x.json"}) == 2);
    CHECK(runMain({"sites", "--max-interior-walls", "3"}) == 2);
}
