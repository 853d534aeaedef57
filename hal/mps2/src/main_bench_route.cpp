// SPDX-License-Identifier: MIT
// Route benchmark on the target: instructions of a full plan (PlanningMap::build plus the whole
// RoutePlanner search, as if done in one go) and of whole "-plus" control ticks, over the same
// walled sites with 16 obstacles and 8 walls as the host (earshot/testbed/site_field.hpp),
// counted with SysTick under QEMU -icount shift=0. The risk switches as in the loop benchmark
// (the paper-s2 jackhammer window), so the inflation governor works too. A benchmark: exit 0
// whatever the figures, 2 only when the counter is not counting instructions.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <new>

#include "board/bench_episode.hpp"
#include "board/console.hpp"
#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/nav/planning_map.hpp"
#include "earshot/nav/route_planner.hpp"
#include "earshot/testbed/obstacle_field.hpp"
#include "earshot/testbed/route_digest.hpp"
#include "earshot/testbed/site_field.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"

namespace {

using earshot::mps2::InstructionCounter;
using earshot::mps2::Line;
namespace nav = earshot::nav;
namespace safety = earshot::safety;

constexpr int kSites = 40;
constexpr int kTickSites = 4;   ///< sites driven closed loop (2 elliptical-plus, 2 circular-plus)
constexpr int kMaxTicks = 500;  ///< 50 s at 10 Hz
constexpr int kMaxSamples = kTickSites * kMaxTicks;

std::uint32_t gPlan[kSites];
std::uint32_t gBuild[kSites];
std::uint32_t gTicks[kMaxSamples];  ///< 8 KB: the true maximum, unsaturated
earshot::sitefield::Site gSite;
earshot::app::LoopConfig gConfig;

/// The plan measurement's map and planner and the tick measurement's loop never live at the
/// same time: one static arena holds either (each has a trivial destructor).
struct PlanPair {
    nav::PlanningMap map;
    nav::RoutePlanner planner;
};
constexpr std::size_t kArenaBytes = sizeof(PlanPair) > sizeof(earshot::mps2::LoopSlot)
                                        ? sizeof(PlanPair)
                                        : sizeof(earshot::mps2::LoopSlot);
alignas(PlanPair) alignas(earshot::mps2::LoopSlot) unsigned char gArena[kArenaBytes];

template <class T>
void sortSamples(T* v, std::uint32_t n) {
    std::make_heap(v, v + n);  // heap sort: iterative (std::sort recurses; the stack gate bounds depth)
    std::sort_heap(v, v + n);
}

__attribute__((noinline)) void measurePlans(InstructionCounter& counter) {
    PlanPair& pair = *new (gArena) PlanPair;
    nav::PlanningMap& gMap = pair.map;
    nav::RoutePlanner& gPlanner = pair.planner;
    std::uint32_t found = 0;
    std::uint32_t maxExpansions = 0;
    std::uint32_t maxOpen = 0;
    for (int i = 0; i < kSites; ++i) {
        earshot::sitefield::makeSite(static_cast<std::uint32_t>(i), safety::kMaxObstacles, gSite);
        nav::PlanStatus status = nav::PlanStatus::Idle;
        gBuild[i] = earshot::mps2::countInstructions(counter, [&] {
            nav::MapParams params;
            (void)gMap.build(gSite.world, gSite.start.position(), gSite.goal, params);
        });
        gPlan[i] = earshot::mps2::countInstructions(counter, [&] {
            nav::MapParams params;
            if (gMap.build(gSite.world, gSite.start.position(), gSite.goal, params) != nav::MapStatus::Ok) return;
            status = gPlanner.begin(gMap);
            while (status == nav::PlanStatus::Searching) status = gPlanner.step(1000);
        });
        found += status == nav::PlanStatus::Found ? 1u : 0u;
        const auto e = static_cast<std::uint32_t>(gPlanner.expansions());
        const auto o = static_cast<std::uint32_t>(gPlanner.peakOpen());
        maxExpansions = e > maxExpansions ? e : maxExpansions;
        maxOpen = o > maxOpen ? o : maxOpen;
    }
    sortSamples(gPlan, kSites);
    sortSamples(gBuild, kSites);
    Line line;
    line.text("route-plan sites=")
        .u32(kSites)
        .text(" found=")
        .u32(found)
        .text(" median=")
        .u32(gPlan[kSites / 2])
        .text(" p90=")
        .u32(gPlan[(kSites * 9) / 10])
        .text(" max=")
        .u32(gPlan[kSites - 1])
        .text(" build_median=")
        .u32(gBuild[kSites / 2])
        .text(" build_max=")
        .u32(gBuild[kSites - 1])
        .text(" max_expansions=")
        .u32(maxExpansions)
        .text(" max_open=")
        .u32(maxOpen)
        .text(" (instructions, 16 obstacles + 8 walls)");
    line.flush();
}

__attribute__((noinline)) void measureTicks(InstructionCounter& counter, bool planRoutes) {
    earshot::mps2::LoopSlot& gLoop = *new (gArena) earshot::mps2::LoopSlot;
    std::uint32_t n = 0;
    std::uint32_t goals = 0;
    for (int i = 0; i < kTickSites; ++i) {
        earshot::sitefield::makeSite(static_cast<std::uint32_t>(i), safety::kMaxObstacles, gSite);
        earshot::sitefield::plusConfig(
            gSite, i % 2 == 0 ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular, gConfig);
        gConfig.planRoutes = planRoutes;
        earshot::testbed::TrialClock clock;
        earshot::testbed::UnicyclePlant plant(gSite.start, 0.1f);
        earshot::app::ControlLoop& loop = gLoop.emplace(gConfig, clock, plant);
        earshot::mps2::runTickEpisode(
            loop, clock, plant, kMaxTicks, counter, [](int tick) { return earshot::benchfield::fieldRisk(tick); },
            [&](std::uint32_t insns, earshot::app::TickOutcome outcome, const safety::FilterOutputs&) {
                gTicks[n++] = insns;
                if (outcome == earshot::app::TickOutcome::GoalReached) {
                    ++goals;
                    return false;
                }
                return outcome != earshot::app::TickOutcome::Unreachable;
            });
    }
    sortSamples(gTicks, n);
    Line line;
    line.text(planRoutes ? "route-tick(+-40) sites=" : "plus-tick-no-planner(+-40) sites=")
        .u32(kTickSites)
        .text(" goals=")
        .u32(goals)
        .text(" ticks=")
        .u32(n)
        .text(" median=")
        .u32(gTicks[n / 2])
        .text(" p99=")
        .u32(gTicks[(n * 99u) / 100u])
        .text(" max=")
        .u32(gTicks[n - 1])
        .text(" (instructions, 16 obstacles + 8 walls, -plus)");
    line.flush();
}

}  // namespace

/// The digest lines the route PIL test compares with the host build (tests/pil).
__attribute__((noinline)) void printDigests() {
    namespace rd = earshot::routedigest;
    {
        PlanPair& pair = *new (gArena) PlanPair;
        for (int i = 0; i < rd::kSites; ++i) {
            Line line;
            rd::formatPlan(i, rd::planSite(i, gSite, pair.map, pair.planner), line);
            line.flush();
        }
    }
    earshot::mps2::LoopSlot& slot = *new (gArena) earshot::mps2::LoopSlot;
    for (int e = 0; e < rd::kEpisodes; ++e) {
        Line line;
        const rd::EpisodeDigest d =
            rd::runEpisode(e, gSite, gConfig,
                           [&](const earshot::app::LoopConfig& config, earshot::testbed::TrialClock& clock,
                               earshot::testbed::UnicyclePlant& plant) -> earshot::app::ControlLoop& {
                               return slot.emplace(config, clock, plant);
                           });
        rd::formatEpisode(e, d, line);
        line.flush();
    }
}

int main() {
    return earshot::mps2::runBenchmark([](InstructionCounter& counter) {
        printDigests();
        measurePlans(counter);
        measureTicks(counter, true);
        measureTicks(counter, false);
        return 0;
    });
}
