// SPDX-License-Identifier: MIT
// The firmware control loop over fake ports: fault handling, goal handling, statistics, no heap.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/app/loop_stats.hpp"
#include "fakes/counting_telemetry.hpp"
#include "fakes/fake_actuator.hpp"
#include "fakes/fake_clock.hpp"
#include "fakes/fake_odometry.hpp"

namespace {

using fakes::CountingTelemetry;
using fakes::FakeActuator;
using fakes::FakeClock;
using fakes::FakeOdometry;

earshot::app::LoopConfig makeConfig() {
    earshot::app::LoopConfig c;
    c.filter.mode = earshot::safety::BarrierMode::Circular;
    (void)c.obstacles.push({earshot::Vec2f(3.0f, 0.0f), 0.4f, 0.2f});
    (void)c.waypoints.push(earshot::Vec2f(8.0f, 0.0f));
    return c;
}

/// One loop over fake ports, its odometry sample valid. `clock` also serves as the execution clock
/// unless `separateExecClock` (then `exec` does); `telemetry` wires `tel`.
struct Rig {
    explicit Rig(bool telemetry = false, bool separateExecClock = false)
        : loop(makeConfig(), clock, separateExecClock ? exec : clock, odom, act, telemetry ? &tel : nullptr) {
        odom.sample.valid = true;
    }
    FakeClock clock;
    FakeClock exec;
    FakeOdometry odom;
    FakeActuator act;
    CountingTelemetry tel;
    earshot::app::ControlLoop loop;
};

}  // namespace

TEST_CASE("odometry faults brake without steering and are counted by kind") {
    Rig rig;
    auto& [clock, exec, odom, act, tel, loop] = rig;
    odom.sample.state.v = 0.5f;
    odom.sample.state.theta = 0.3f;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Filtered);
    CHECK(act.last.omegaRadps != 0.0f);  // steering towards the goal

    clock.nowUs_ = 100000;
    odom.status = hal::Status::NotReady;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    // Brake on the last good speed: a = -v/dt clamped to a_max, no steering, speed command 0.
    CHECK(static_cast<double>(act.last.accelMps2) == doctest::Approx(-2.5));
    CHECK(act.last.omegaRadps == 0.0f);
    CHECK(act.last.velocityMps == 0.0f);
    CHECK(loop.faults().odometry.notReady == 1);

    clock.nowUs_ = 200000;
    odom.status = hal::Status::Ok;
    odom.sample.timestampUs = 0;  // 200 ms old: stale only beyond odometry.maxAgeUs = 200 ms
    // A good sample, but the NotReady fault is held until 3 good ones in a row (docs/reliability.md).
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.holdTicks == 1);
    clock.nowUs_ = 300000;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.stale == 1);

    odom.sample.timestampUs = 300000;
    odom.sample.state.x = NAN;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.invalid == 1);
    odom.sample.state.x = 0.0f;
    odom.sample.valid = false;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.invalid == 2);
    odom.status = hal::Status::Error;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.error == 1);
    CHECK(act.writes == 7);
}

TEST_CASE("invalid risk means full margin, the inflated barrier is what the filter used") {
    Rig rig(true);
    auto& [clock, exec, odom, act, tel, loop] = rig;
    odom.sample.state.x = 1.0f;
    (void)loop.tick({NAN});
    CHECK(loop.faults().risk.riskInvalid == 1);
    CHECK(loop.lastRisk() == 1.0f);
    CHECK(tel.lastRisk == 1.0f);
    // The record carries the filter's barrier terms (plain data, no pointer into the loop).
    CHECK(tel.lastBarrierCount == 1);
    CHECK(tel.lastFirstH1 == loop.lastOutputs().barriers[0].h1);
    CHECK(tel.lastFilterStatus == static_cast<unsigned>(loop.lastOutputs().status));
    // h1 of the circle of radius r + d = 0.6 at distance 2: (2/0.6)^2 - 1.
    CHECK(static_cast<double>(loop.lastOutputs().barriers[0].h1) == doctest::Approx(4.0 / 0.36 - 1.0).epsilon(1e-5));
    (void)loop.tick({2.0f});
    CHECK(loop.faults().risk.riskInvalid == 2);
    (void)loop.tick({0.0f});
    CHECK(loop.faults().risk.riskInvalid == 2);
    CHECK(static_cast<double>(loop.lastOutputs().barriers[0].h1) == doctest::Approx(4.0 / 0.16 - 1.0).epsilon(1e-5));
    CHECK(tel.records == 3);
}

TEST_CASE("reaching the last waypoint brakes and reports GoalReached, actuator errors are counted") {
    Rig rig;
    auto& [clock, exec, odom, act, tel, loop] = rig;
    odom.sample.state.x = 7.9f;
    odom.sample.state.v = 0.1f;
    act.status = hal::Status::Error;
    CHECK(loop.tick({0.0f}) == earshot::app::TickOutcome::GoalReached);
    CHECK(static_cast<double>(act.last.accelMps2) == doctest::Approx(-1.0));
    CHECK(loop.faults().actuatorError == 1);
}

TEST_CASE("loop statistics: Welford mean and variance match a two-pass double computation") {
    earshot::app::DurationStats stats;
    std::vector<double> xs;
    std::uint32_t seed = 12345u;
    for (int i = 0; i < 10000; ++i) {
        seed = seed * 1664525u + 1013904223u;
        const std::uint32_t x = 900u + (seed >> 22);  // 900..1923 us
        stats.add(x);
        xs.push_back(x);
    }
    double mean = 0.0;
    for (const double x : xs) mean += x;
    mean /= static_cast<double>(xs.size());
    double var = 0.0;
    for (const double x : xs) var += (x - mean) * (x - mean);
    var /= static_cast<double>(xs.size() - 1);
    CHECK(static_cast<double>(stats.meanUs()) == doctest::Approx(mean).epsilon(1e-4));
    CHECK(static_cast<double>(stats.varianceUs2()) == doctest::Approx(var).epsilon(1e-3));
    CHECK(stats.count() == 10000u);
    CHECK(stats.minUs() >= 900u);
    CHECK(stats.maxUs() <= 1923u);
}

TEST_CASE("overruns and slips are counted from the clocks") {
    Rig rig(false, true);
    auto& [clock, exec, odom, act, tel, loop] = rig;
    (void)loop.tick({0.0f});
    clock.nowUs_ = 100000;
    (void)loop.tick({0.0f});
    clock.nowUs_ = 260000;  // 160 ms after the previous start: a slip
    (void)loop.tick({0.0f});
    CHECK(loop.stats().slips == 1);
    CHECK(loop.stats().period.count() == 2);
    CHECK(loop.stats().period.maxUs() == 160000u);
    CHECK(loop.stats().overruns == 0);
}

TEST_CASE("a control tick allocates nothing") {
    Rig rig(true);
    auto& [clock, exec, odom, act, tel, loop] = rig;
    odom.sample.state.v = 0.4f;
    alloc_count::Scope scope;
    for (int i = 0; i < 100; ++i) {
        clock.nowUs_ += 100000;
        odom.sample.timestampUs = clock.nowUs_;
        odom.sample.state.x += 0.04f;
        (void)loop.tick({i % 2 == 0 ? 0.0f : 1.0f});
    }
    CHECK(scope.counts().total() == 0u);
}
