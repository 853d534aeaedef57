// SPDX-License-Identifier: MIT
// The control step never touches the heap: 10,000 filter steps under an armed allocation counter,
// with positive controls that prove the counter counts.
#include <doctest/doctest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "earshot/control/waypoint_tracker.hpp"
#include "earshot/safety/safety_filter.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

TEST_CASE("10,000 filter steps with 16 obstacles allocate nothing") {
    // One filter per barrier mode (the mode is a parameter), cycled through tick by tick.
    auto paramsFor = [](safety::BarrierMode mode) {
        safety::FilterParams params;
        params.mode = mode;
        return params;
    };
    safety::SafetyFilter filters[3] = {safety::SafetyFilter(paramsFor(safety::BarrierMode::Nominal)),
                                       safety::SafetyFilter(paramsFor(safety::BarrierMode::Circular)),
                                       safety::SafetyFilter(paramsFor(safety::BarrierMode::Elliptical))};
    safety::World world;
    safety::FilterInputs in;
    in.goal = Vec2f(9, 5);
    for (int i = 0; i < safety::kMaxObstacles; ++i) {
        REQUIRE(world.obstacles.push({Vec2f(1.0f + 0.5f * float(i), 2.0f + 0.3f * float(i % 5)), 0.3f, 0.1f}));
    }
    safety::FilterOutputs out;
    earshot::control::WaypointTracker tracker;
    const Vec2f waypoints[] = {Vec2f(4, 1), Vec2f(9, 5)};
    (void)tracker.load(waypoints, 2, 0.25f);
    float checksum = 0.0f;
    alloc_count::Counts counts;
    {
        alloc_count::Scope scope;
        for (int k = 0; k < 10000; ++k) {
            in.state = UnicycleState{0.001f * float(k), 1.0f + 0.0003f * float(k), 0.4f, 0.01f * float(k % 300)};
            in.risk = (k / 50) % 2 ? 1.0f : 0.0f;
            (void)tracker.update(in.state.position());
            in.goal = tracker.current();
            filters[k % 3].step(world, in, out);
            checksum += out.u.x() + out.u.y();
        }
        counts = scope.counts();
    }
    CHECK(std::isfinite(checksum));
    CHECK(counts.news == 0);
    CHECK(counts.mallocs == 0);
}

TEST_CASE("positive control: the counter sees operator new and malloc") {
    alloc_count::Counts counts;
    {
        alloc_count::Scope scope;
        // Direct calls of the replaceable allocation functions: unlike new-expressions, the
        // optimiser may not elide them (GCC -O2 drops an unused make_unique).
        void* volatile a = ::operator new(32);
        void* volatile b = ::operator new[](64);
        ::operator delete(a);
        ::operator delete[](b);
        void* volatile raw = std::malloc(64);
        std::free(raw);
        counts = scope.counts();
    }
    CHECK(counts.news >= 2);
    if (alloc_count::mallocCountingActive()) {
        CHECK(counts.mallocs >= 1);
    } else {
        MESSAGE("malloc interposition is off under AddressSanitizer; operator new is still counted");
    }
}
