// SPDX-License-Identifier: MIT
// Loop-latency benchmark on the target: instructions per control step for m = 1, 2, 4, 8 and 16
// obstacles over the same random obstacle fields as the host loop_bench
// (earshot/testbed/obstacle_field.hpp), counted with SysTick under QEMU -icount shift=0.
// For each m, closed-loop episodes of the on-target plant (elliptical and circular barriers
// alternating, as on the host; the paper-s2 jackhammer window as the risk) are run and every tick
// is counted two ways:
//  - loop-step: SafetyFilter::step(world, inputs, outputs) in place (what the host benchmark times), repeated
//    kRepeats times per tick on identical inputs to get below the 40-instruction resolution;
//  - loop-tick: the whole app::ControlLoop::tick over the same episode (+-40 instructions).
// Prints min / median / p99 / max / mean per m. A benchmark: exit 0 whatever the figures, 2 only
// when the counter is not counting instructions. Instructions are not cycles.
#include <algorithm>
#include <cstdint>
#include <new>

#include "board/bench_episode.hpp"
#include "board/console.hpp"
#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/control/waypoint_tracker.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/testbed/obstacle_field.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"

namespace {

using earshot::Vec2f;
using earshot::mps2::InstructionCounter;
using earshot::mps2::Line;
namespace safety = earshot::safety;
namespace field = earshot::benchfield;

constexpr int kEpisodes = 4;    ///< field episodes 0..3 of each m (the host records 0..39)
constexpr int kMaxTicks = 600;  ///< 60 s at 10 Hz, the paper scenarios' time limit
constexpr std::uint32_t kRepeats = 4;
constexpr int kMaxSamples = kEpisodes * kMaxTicks;

struct Stats {
    std::uint32_t count = 0;
    std::uint32_t min = 0;
    std::uint32_t median = 0;
    std::uint32_t p99 = 0;
    std::uint32_t max = 0;
    std::uint32_t mean = 0;
    std::uint32_t goals = 0;
    std::uint32_t active = 0;     ///< ticks where the filter changed the nominal command
    std::uint32_t saturated = 0;  ///< samples clipped at 65,535 (then min/median/max are lower bounds)
};

// uint16 (saturating): a step is ~20k instructions at most; 2,400 samples keep the RAM gate
// (16 KiB with the 2 KB ControlLoop) in reach.
constexpr std::uint32_t kSampleMax = 0xFFFFu;
std::uint16_t gSamples[kMaxSamples];
// Static, filled field by field: temporaries of these would land on the 4 KiB stack.
field::Field gField;
safety::World gWorld;
/// The filter in static storage (2.7 KB with its scratch: too big for the 4 KiB stack budget),
/// rebuilt per episode; it has a trivial destructor.
alignas(safety::SafetyFilter) unsigned char gFilterSlot[sizeof(safety::SafetyFilter)];
safety::FilterInputs gInputs;
safety::FilterOutputs gOutputs;
earshot::app::LoopConfig gConfig;
earshot::mps2::LoopSlot gLoop;

void store(std::uint32_t index, std::uint32_t instructions) {
    gSamples[index] = static_cast<std::uint16_t>(instructions < kSampleMax ? instructions : kSampleMax);
}

void summarise(std::uint32_t count, Stats& s) {
    s.count = count;
    if (count == 0u) {
        return;
    }
    // Heap sort: iterative (std::sort's introsort recurses, which the stack gate cannot bound).
    std::make_heap(gSamples, gSamples + count);
    std::sort_heap(gSamples, gSamples + count);
    std::uint64_t total = 0;
    for (std::uint32_t i = 0; i < count; ++i) {
        total += gSamples[i];
        s.saturated += gSamples[i] == kSampleMax ? 1u : 0u;
    }
    s.min = gSamples[0];
    s.median = gSamples[count / 2u];
    const std::uint32_t p99 = static_cast<std::uint32_t>((static_cast<std::uint64_t>(count) * 99u) / 100u);
    s.p99 = gSamples[p99 < count ? p99 : count - 1u];
    s.max = gSamples[count - 1u];
    s.mean = static_cast<std::uint32_t>(total / count);
}

safety::BarrierMode modeOf(int episode) {
    return episode % 2 == 0 ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
}

// noinline (here and below): each measurement's frame stays out of main's, so the deepest stack
// path is main + one measurement, not the sum of all of them.
__attribute__((noinline)) Stats measureStep(int m, InstructionCounter& counter) {
    Stats s;
    std::uint32_t n = 0;
    for (int e = 0; e < kEpisodes; ++e) {
        field::makeField(m, static_cast<std::uint32_t>(e), gField);
        safety::FilterParams params;
        params.mode = modeOf(e);
        safety::SafetyFilter& filter = *new (gFilterSlot) safety::SafetyFilter{params};
        earshot::control::WaypointTracker tracker;
        (void)tracker.load(&gField.goal, 1, 0.25f);
        gWorld.obstacles = gField.obstacles;
        earshot::testbed::UnicyclePlant plant(gField.start, 0.1f);
        for (int tick = 0; tick < kMaxTicks && n < static_cast<std::uint32_t>(kMaxSamples); ++tick) {
            hal::OdomSample odom;
            (void)plant.read(odom);
            if (tracker.update(odom.state.position())) {
                ++s.goals;
                break;
            }
            gInputs.state = odom.state;
            gInputs.goal = tracker.current();
            gInputs.risk = field::fieldRisk(tick);
            store(n++, earshot::mps2::countInstructions(counter, [&] {
                           for (std::uint32_t r = 0; r < kRepeats; ++r) {
                               filter.step(gWorld, gInputs, gOutputs);
                           }
                       }) / kRepeats);
            s.active += earshot::mps2::filterActive(gOutputs.u, gOutputs.uNom) ? 1u : 0u;
            earshot::mps2::drivePlant(plant, gOutputs.u, gOutputs.vCommandMps, tick);
        }
    }
    summarise(n, s);
    return s;
}

__attribute__((noinline)) Stats measureTick(int m, InstructionCounter& counter) {
    Stats s;
    std::uint32_t n = 0;
    for (int e = 0; e < kEpisodes; ++e) {
        field::makeField(m, static_cast<std::uint32_t>(e), gField);
        gConfig.obstacles.clear();
        for (const safety::Obstacle& o : gField.obstacles) {
            (void)gConfig.obstacles.push(o);
        }
        gConfig.filter.mode = modeOf(e);
        gConfig.waypoints.clear();
        (void)gConfig.waypoints.push(gField.goal);
        earshot::testbed::TrialClock clock;
        earshot::testbed::UnicyclePlant plant(gField.start, 0.1f);
        earshot::app::ControlLoop& loop = gLoop.emplace(gConfig, clock, plant);
        // kEpisodes * kMaxTicks samples fit: an episode ends at the goal or after kMaxTicks.
        earshot::mps2::runTickEpisode(
            loop, clock, plant, kMaxTicks, counter, [](int tick) { return field::fieldRisk(tick); },
            [&](std::uint32_t insns, earshot::app::TickOutcome outcome, const safety::FilterOutputs& out) {
                if (outcome == earshot::app::TickOutcome::GoalReached) {
                    ++s.goals;
                    return false;
                }
                store(n++, insns);
                s.active += earshot::mps2::filterActive(out.u, out.uNom) ? 1u : 0u;
                return true;
            });
    }
    summarise(n, s);
    return s;
}

__attribute__((noinline)) void report(const char* what, int m, const Stats& s) {
    Line line;
    line.text(what)
        .text(" m=")
        .i32(m)
        .text(" ticks=")
        .u32(s.count)
        .text(" goals=")
        .u32(s.goals)
        .text(" active=")
        .u32(s.active)
        .text(" min=")
        .u32(s.min)
        .text(" median=")
        .u32(s.median)
        .text(" p99=")
        .u32(s.p99)
        .text(" max=")
        .u32(s.max)
        .text(" mean=")
        .u32(s.mean)
        .text(" saturated=")
        .u32(s.saturated)
        .text(" (instructions, not cycles)");
    line.flush();
}

}  // namespace

int main() {
    return earshot::mps2::runBenchmark([](InstructionCounter& counter) {
        constexpr int kCounts[] = {1, 2, 4, 8, 16};
        for (const int m : kCounts) {
            report("loop-step", m, measureStep(m, counter));
        }
        for (const int m : kCounts) {
            report("loop-tick(+-40)", m, measureTick(m, counter));
        }
        return 0;
    });
}
