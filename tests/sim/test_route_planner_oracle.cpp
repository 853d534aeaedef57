// SPDX-License-Identifier: MIT
// The firmware route planner against the grid oracle (sim::GridOracle, double precision, a fine
// 2 cm grid) on random sites: loose discs, clusters, rings, walled boxes and walls with doorways.
// Two oracles bracket the planner's clearance c: one at c - 2.5 cm (a larger free space), one
// at c + 2.5 cm (a smaller one), so that a cell-sized error cannot decide a case:
//  - the upper oracle finds a route => one exists at c (with room) => the planner must find one;
//  - the lower oracle finds none => none exists at c => the planner must say Unreachable;
//  - length: the planner claims the shortest route at c, L. The lower oracle's true length is at
//    most L and its grid length at most 1.0275 x that + 3 h (its documented bound), so
//    L >= (lower - 3 h) / 1.0275; the upper oracle's true length is at least L and its grid
//    length does not undercut its true length (but for knight-move sagittas, < 1 mm here), so
//    L <= upper + tolerance.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "earshot/nav/route_planner.hpp"
#include "lcg.hpp"
#include "nav_sites.hpp"
#include "sim/grid_oracle.hpp"

namespace nav = earshot::nav;

namespace {

constexpr double kClearance = 0.05;
constexpr double kBand = 0.025;
constexpr double kH = 0.02;
constexpr double kDirectionError = 1.0275;

sim::GridWorld gridOf(const support::NavSite& s, double clearance) {
    sim::GridWorld g;
    g.widthM = 12.0;  // every shape of a site lies in [0.5, 11.5]^2: shortest routes stay inside
    g.heightM = 12.0;
    for (const support::SiteDisc& d : s.discs) g.obstacles.push_back({{d.x, d.y}, d.r, d.d});
    for (const support::SiteWall& w : s.walls) g.walls.push_back({{w.ax, w.ay}, {w.bx, w.by}});
    g.wallClearanceM = s.wallClearance;
    g.clearanceM = clearance;
    g.cellM = kH;
    return g;
}

}  // namespace

TEST_CASE("route planner against the grid oracle: reachability and the shortest length on random sites") {
    support::Lcg rng{99};
    static nav::RoutePlanner planner;
    int compared = 0, bothReachable = 0, bothUnreachable = 0, inBand = 0;
    int maxExpansions = 0, maxPeakOpen = 0, overflowed = 0;
    double worstHigh = 0.0;  // max of L_plan / upper oracle
    double worstLow = 1e9;   // min of L_plan / lower-bound
    for (int k = 0; k < 160; ++k) {
        const support::NavSite s = support::randomNavSite(rng, kClearance, 0.12);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        nav::PlanStatus status = planner.begin(map);
        while (status == nav::PlanStatus::Searching) status = planner.step(1000);
        maxExpansions = std::max(maxExpansions, planner.expansions());
        maxPeakOpen = std::max(maxPeakOpen, planner.peakOpen());
        overflowed += planner.overflowed() ? 1 : 0;

        const sim::GridOracle lower(gridOf(s, kClearance - kBand));
        const sim::GridOracle upper(gridOf(s, kClearance + kBand));
        double lowLength = 0.0, highLength = 0.0;
        const bool lowReach = lower.route({s.sx, s.sy}, {s.gx, s.gy}, lowLength);
        const bool highReach = upper.route({s.sx, s.sy}, {s.gx, s.gy}, highLength);
        CAPTURE(k);
        CAPTURE(static_cast<int>(status));
        CHECK(status != nav::PlanStatus::Exhausted);
        ++compared;
        if (highReach) {
            ++bothReachable;
            REQUIRE(status == nav::PlanStatus::Found);
            const double l = planner.route().lengthM;
            CAPTURE(l);
            CAPTURE(lowLength);
            CAPTURE(highLength);
            CHECK(l >= (lowLength - 3 * kH) / kDirectionError - 1e-3);
            CHECK(l <= highLength + 1e-3 + 1e-4 * highLength);
            worstHigh = std::max(worstHigh, l / highLength);
            worstLow = std::min(worstLow, l / ((lowLength - 3 * kH) / kDirectionError));
        } else if (!lowReach) {
            ++bothUnreachable;
            CHECK(status == nav::PlanStatus::Unreachable);
        } else {
            ++inBand;  // a gap within 2.5 cm of the keep-outs: either answer is right
        }
    }
    MESSAGE("grid oracle: " << compared << " sites, " << bothReachable << " reachable, " << bothUnreachable
                            << " unreachable, " << inBand << " within the band; L_plan / upper oracle <= " << worstHigh
                            << ", L_plan / lower bound >= " << worstLow << "; max expansions " << maxExpansions
                            << ", peak open " << maxPeakOpen << ", " << overflowed << " overflowed");
    CHECK(bothReachable >= 80);
    CHECK(bothUnreachable >= 25);
}

TEST_CASE("route planner against the grid oracle: searches whose open list overflowed still find a route") {
    // The exhaustive search (every disc from the start) is the one that fills its open list.
    // When the open list is full it keeps its better half (route_planner.hpp): the search then
    // still finds a route wherever one exists, never shorter than the shortest, but it may be
    // longer. The figure that users see, the driven path over the oracle's, is the sites sweep's
    // (docs/navigation.md); here the excess is bounded loosely and reported.
    support::Lcg rng{31337};
    static nav::RoutePlanner planner;
    int checked = 0;
    double worstExcess = 1.0;
    for (int k = 0; k < 6000 && checked < 8; ++k) {
        const support::NavSite s = support::randomNavSite(rng, kClearance, 0.12);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        nav::PlanStatus status = planner.begin(map, nav::SearchScope::Exhaustive);
        while (status == nav::PlanStatus::Searching) status = planner.step(1000);
        if (!planner.overflowed()) continue;
        ++checked;
        const sim::GridOracle lower(gridOf(s, kClearance - kBand));
        const sim::GridOracle upper(gridOf(s, kClearance + kBand));
        double lowLength = 0.0, highLength = 0.0;
        const bool lowReach = lower.route({s.sx, s.sy}, {s.gx, s.gy}, lowLength);
        const bool highReach = upper.route({s.sx, s.sy}, {s.gx, s.gy}, highLength);
        CAPTURE(k);
        CAPTURE(static_cast<int>(status));
        MESSAGE("overflowed site " << k << ": status " << static_cast<int>(status) << ", peak open "
                                   << planner.peakOpen() << ", expansions " << planner.expansions() << ", length "
                                   << planner.route().lengthM << ", oracles " << lowLength << " / " << highLength);
        if (highReach) {
            REQUIRE(status == nav::PlanStatus::Found);
            const double excess = planner.route().lengthM / highLength;
            worstExcess = excess > worstExcess ? excess : worstExcess;
            CHECK(excess <= 1.5);
            CHECK(planner.route().lengthM >= (lowLength - 3 * kH) / kDirectionError - 1e-3);
        } else if (!lowReach) {
            CHECK(status != nav::PlanStatus::Found);
        }
    }
    MESSAGE("overflowed searches: " << checked << ", route / upper oracle <= " << worstExcess);
    CHECK(checked >= 4);
}

TEST_CASE("route planner: the focused search finds the exhaustive search's route length on random sites") {
    // The focused search turns only around the discs found in the way; the exhaustive one
    // around every disc (the reference). Same reachability everywhere; the same length where
    // the reference did not overflow (then the reference is the shortest route over every
    // disc), and never shorter than it.
    support::Lcg rng{4242};
    static nav::RoutePlanner focused;
    static nav::RoutePlanner reference;
    int compared = 0, found = 0, same = 0, fellBack = 0;
    double worst = 1.0;
    for (int k = 0; k < 2000; ++k) {
        const support::NavSite s = support::randomNavSite(rng, kClearance, 0.12);
        nav::PlanningMap map;
        REQUIRE(map.build(s.world(), s.start(), s.goal(), nav::MapParams{kClearance}) == nav::MapStatus::Ok);
        nav::PlanStatus a = focused.begin(map);
        while (a == nav::PlanStatus::Searching) a = focused.step(1000);
        nav::PlanStatus b = reference.begin(map, nav::SearchScope::Exhaustive);
        while (b == nav::PlanStatus::Searching) b = reference.step(1000);
        if (reference.overflowed()) continue;
        CAPTURE(k);
        ++compared;
        CHECK(a == b);
        fellBack += focused.exhaustive() ? 1 : 0;
        if (a != nav::PlanStatus::Found || b != nav::PlanStatus::Found) continue;
        ++found;
        const double lf = focused.route().lengthM;
        const double lr = reference.route().lengthM;
        CHECK(lf >= lr - 1e-4 * lr);
        worst = std::max(worst, lf / lr);
        same += lf <= lr + 1e-4 * lr ? 1 : 0;
    }
    MESSAGE("focused against exhaustive: " << compared << " sites, " << found << " routes, " << same
                                           << " of the same length, worst ratio " << worst << ", " << fellBack
                                           << " fell back to the exhaustive search");
    CHECK(found >= 1000);
    CHECK(same >= found - found / 100);  // at least 99 % the shortest over every disc
    CHECK(worst <= 1.05);
}
