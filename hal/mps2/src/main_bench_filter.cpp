// SPDX-License-Identifier: MIT
// Instructions per control tick with 2, 4, 8 and 16 obstacles, counted with SysTick under QEMU
// -icount shift=0, two ways, each over a closed loop of the on-target plant through a field of
// obstacles (elliptical barriers, full audio risk so every margin is inflated):
//  - filter-step: SafetyFilter::step alone, repeated kRepeats times per tick on identical
//    inputs (identical cost) to get below the counter's 40-instruction resolution;
//  - control-tick: the whole app::ControlLoop::tick (odometry read, waypoint tracker, the
//    filter step, actuator write, LoopStats), once per tick (+-40 instructions).
// The targets (<= 5,000 with 2 obstacles, <= 25,000 with 16) are checked on the whole tick.
// Exit status: 0 when they hold, 1 when one is exceeded, 2 when the counter is not counting
// instructions. Instructions are not cycles (see docs/firmware.md).
#include <cstdint>
#include <new>

#include "board/bench_episode.hpp"
#include "board/console.hpp"
#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"

namespace {

using earshot::Vec2f;
using earshot::mps2::InstructionCounter;
using earshot::mps2::Line;
namespace safety = earshot::safety;

constexpr int kTicks = 150;
constexpr std::uint32_t kRepeats = 8;

struct Figures {
    std::uint32_t maxInsns = 0;
    std::uint32_t meanInsns = 0;
    std::uint32_t activeTicks = 0;  ///< ticks where the filter changed the nominal command
    std::uint32_t infeasibleTicks = 0;
};

// Deterministic obstacle field along the path (0,0) -> (12,0): centres spread over x in
// [1.5, 10.5] and alternating sides, so several barriers are near the robot at every tick.
void placeObstacles(safety::World& world, int count) {
    world.obstacles.resize(count);
    std::uint32_t lcg = 12345u;
    for (int i = 0; i < count; ++i) {
        lcg = lcg * 1664525u + 1013904223u;
        const float jitter = static_cast<float>(lcg >> 8) / 16777216.0f;  // [0, 1)
        const float x = 1.5f + 9.0f * static_cast<float>(i) / static_cast<float>(count > 1 ? count - 1 : 1);
        const float side = (i % 2 == 0) ? 1.0f : -1.0f;
        safety::Obstacle& o = world.obstacles[i];
        o.center = Vec2f(x, side * (0.35f + 0.5f * jitter));
        o.radiusM = 0.3f;
        o.dBaseM = 0.2f;
    }
}

safety::World gWorld;
/// The filter in static storage (2.7 KB with its scratch: too big for the 4 KiB stack budget),
/// rebuilt per episode; it has a trivial destructor.
alignas(safety::SafetyFilter) unsigned char gFilterSlot[sizeof(safety::SafetyFilter)];
safety::FilterInputs gInputs;
safety::FilterOutputs gOutputs;

earshot::mps2::LoopSlot gLoop;

/// One tick's instructions into the figures.
void record(Figures& fig, std::uint64_t& total, std::uint32_t insns, bool active, safety::FilterStatus status) {
    total += insns;
    fig.maxInsns = insns > fig.maxInsns ? insns : fig.maxInsns;
    fig.activeTicks += active ? 1u : 0u;
    fig.infeasibleTicks += status == safety::FilterStatus::Infeasible ? 1u : 0u;
}

// The whole control tick: ControlLoop over the same obstacle field and plant, no telemetry.
// noinline (here and below): each measurement's frame stays out of main's, so the deepest stack
// path is main + one measurement, not the sum of all of them.
__attribute__((noinline)) Figures measureControlTick(int obstacles, InstructionCounter& counter) {
    // Static, and filled field by field: assigning a temporary (x = T{}) would put a 0.3-0.6 KB
    // copy on the stack under the measured call chain.
    static safety::World field;
    placeObstacles(field, obstacles);
    static earshot::app::LoopConfig config;
    config.obstacles.clear();
    for (const safety::Obstacle& o : field.obstacles) {
        (void)config.obstacles.push(o);
    }
    config.filter.mode = safety::BarrierMode::Elliptical;
    config.waypoints.clear();
    (void)config.waypoints.push(Vec2f(12.0f, 0.0f));
    earshot::testbed::TrialClock clock;
    earshot::testbed::UnicyclePlant plant(earshot::UnicycleState{0.0f, 0.0f, 0.0f, 0.0f}, 0.1f);
    earshot::app::ControlLoop& loop = gLoop.emplace(config, clock, plant);

    Figures fig;
    std::uint64_t total = 0;
    earshot::mps2::runTickEpisode(
        loop, clock, plant, kTicks, counter, [](int) { return 1.0f; },
        [&](std::uint32_t insns, earshot::app::TickOutcome outcome, const safety::FilterOutputs& out) {
            const bool active =
                outcome == earshot::app::TickOutcome::Filtered && earshot::mps2::filterActive(out.u, out.uNom);
            record(fig, total, insns, active, out.status);
            return true;
        });
    fig.meanInsns = static_cast<std::uint32_t>(total / kTicks);
    return fig;
}

__attribute__((noinline)) Figures measure(int obstacles, InstructionCounter& counter) {
    safety::FilterParams params;
    params.mode = safety::BarrierMode::Elliptical;
    safety::SafetyFilter& filter = *new (gFilterSlot) safety::SafetyFilter{params};
    placeObstacles(gWorld, obstacles);
    gInputs.goal = Vec2f(12.0f, 0.0f);
    gInputs.risk = 1.0f;
    earshot::testbed::UnicyclePlant plant(earshot::UnicycleState{0.0f, 0.0f, 0.0f, 0.0f}, 0.1f);

    Figures fig;
    std::uint64_t total = 0;
    for (int tick = 0; tick < kTicks; ++tick) {
        hal::OdomSample odom;
        (void)plant.read(odom);
        gInputs.state = odom.state;
        Vec2f u = Vec2f::Zero();
        Vec2f uNom = Vec2f::Zero();
        safety::FilterStatus status = safety::FilterStatus::Ok;
        const std::uint32_t insns = earshot::mps2::countInstructions(counter,
                                                                     [&] {
                                                                         for (std::uint32_t r = 0; r < kRepeats; ++r) {
                                                                             filter.step(gWorld, gInputs, gOutputs);
                                                                             u = gOutputs.u;
                                                                             uNom = gOutputs.uNom;
                                                                             status = gOutputs.status;
                                                                         }
                                                                     }) /
                                    kRepeats;
        record(fig, total, insns, earshot::mps2::filterActive(u, uNom), status);
        earshot::mps2::drivePlant(plant, u, 0.0f, tick);
    }
    fig.meanInsns = static_cast<std::uint32_t>(total / kTicks);
    return fig;
}

__attribute__((noinline)) void report(const char* what, int obstacles, const Figures& fig, std::uint32_t target,
                                      bool over) {
    Line line;
    line.text(what)
        .text(" obstacles=")
        .i32(obstacles)
        .text(" ticks=")
        .i32(kTicks)
        .text(" max_insns=")
        .u32(fig.maxInsns)
        .text(" mean_insns=")
        .u32(fig.meanInsns)
        .text(" active_ticks=")
        .u32(fig.activeTicks)
        .text(" infeasible_ticks=")
        .u32(fig.infeasibleTicks);
    if (target != 0u) {
        line.text(" target=").u32(target).text(over ? " OVER" : " ok");
    }
    line.text(" (instructions, not cycles)");
    line.flush();
}

}  // namespace

int main() {
    return earshot::mps2::runBenchmark([](InstructionCounter& counter) {
        int failures = 0;
        constexpr int kCounts[] = {2, 4, 8, 16};
        for (const int n : kCounts) {
            report("filter-step", n, measure(n, counter), 0u, false);
        }
        for (const int n : kCounts) {
            const Figures fig = measureControlTick(n, counter);
            const std::uint32_t target = n == 2 ? 5000u : (n == 16 ? 25000u : 0u);
            const bool over = target != 0u && fig.maxInsns > target;
            failures += over ? 1 : 0;
            report("control-tick(+-40)", n, fig, target, over);
        }
        return failures == 0 ? 0 : 1;
    });
}
