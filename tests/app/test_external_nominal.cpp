// SPDX-License-Identifier: MIT
// The external-nominal mode: a planner's (v, omega) command, turned into (a, omega), guarded by
// the filter, and braked on when it is missing or unusable. Oracles: the conversion rule in
// double, a brute-force QP over the filter's own constraint rows, and a double-precision RK4
// unicycle for the closed loop.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earshot/app/control_loop.hpp"
#include "earshot/app/external_nominal.hpp"
#include "fakes/fake_actuator.hpp"
#include "fakes/fake_clock.hpp"
#include "fakes/scripted_command.hpp"
#include "fakes/scripted_odometry.hpp"
#include "qp_oracle.hpp"
#include "unicycle_reference.hpp"

namespace app = earshot::app;
namespace safety = earshot::safety;
using earshot::Vec2f;

namespace {

constexpr double kDt = 0.1;
constexpr std::uint64_t kPeriodUs = 100000;
constexpr float kAMax = 2.5f;
constexpr float kOmegaMax = 1.0f;

/// The documented rule, in double: a = clamp((clamp(v_cmd, -rev, vmax) - v) / max(tau, dt)).
double referenceAccel(double vCmd, double v, const app::ExternalCommandLimits& l) {
    const double vRef = std::clamp(vCmd, -static_cast<double>(l.vReverseMaxMps), static_cast<double>(l.vMaxMps));
    const double tau = std::max(static_cast<double>(l.speedTimeConstantS), kDt);
    return std::clamp((vRef - v) / tau, -static_cast<double>(kAMax), static_cast<double>(kAMax));
}

app::LoopConfig externalConfig(safety::BarrierMode mode) {
    app::LoopConfig c;
    c.filter.mode = mode;
    c.nominal = app::NominalSource::External;
    c.external.maxAgeUs = 250000;
    c.external.vMaxMps = 1.0f;
    c.odometry.maxAgeUs = 2 * kPeriodUs;
    return c;
}

struct Rig {
    explicit Rig(const app::LoopConfig& config) : odom(clock), loop(config, clock, clock, odom, act, nullptr, &cmd) {}
    fakes::FakeClock clock;
    fakes::FakeActuator act;
    fakes::ScriptedOdometry odom;
    fakes::ScriptedCommand cmd;
    app::ControlLoop loop;

    app::TickOutcome step() {
        const app::TickOutcome out = loop.tick(app::RiskSample{});
        for (int j = 0; j < 100; ++j) {
            odom.s = reference::rk4Step(odom.s, act.last.accelMps2, act.last.omegaRadps, kDt / 100);
        }
        clock.nowUs_ += kPeriodUs;
        return out;
    }
};

}  // namespace

TEST_CASE("external nominal: the velocity command becomes (a, omega) by the documented rule") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> speed(-2.0f, 2.0f);
    std::uniform_real_distribution<float> turn(-3.0f, 3.0f);
    std::uniform_real_distribution<float> tau(0.0f, 0.5f);
    std::uniform_real_distribution<float> rev(0.0f, 0.5f);
    for (int i = 0; i < 2000; ++i) {
        app::ExternalCommandLimits limits;
        limits.vMaxMps = 1.2f;
        limits.vReverseMaxMps = i % 2 == 0 ? 0.0f : rev(rng);
        limits.speedTimeConstantS = i % 3 == 0 ? 0.0f : tau(rng);
        app::ExternalNominal stage(limits, kAMax, kOmegaMax, static_cast<float>(kDt));
        const float vCmd = speed(rng);
        const float omegaCmd = turn(rng);
        const float v = speed(rng);
        const hal::VelocityCommand c{vCmd, omegaCmd, 1000, true};
        const app::ExternalNominalCommand n = stage.update(hal::Status::Ok, c, v, 1000 + 50000);
        REQUIRE(n.usable);
        CHECK(n.uNom.x() == doctest::Approx(referenceAccel(vCmd, v, limits)).epsilon(1e-5));
        CHECK(n.uNom.y() == doctest::Approx(std::clamp(static_cast<double>(omegaCmd), -1.0, 1.0)));
        const bool clamped = vCmd > limits.vMaxMps || vCmd < -limits.vReverseMaxMps || std::fabs(omegaCmd) > kOmegaMax;
        CHECK(stage.faults().clamped == (clamped ? 1u : 0u));
    }
}

TEST_CASE("external nominal: missing, stale, invalid and failed commands brake, each counted") {
    app::ExternalCommandLimits limits;
    limits.maxAgeUs = 250000;
    app::ExternalNominal stage(limits, kAMax, kOmegaMax, static_cast<float>(kDt));
    const float v = 0.8f;
    const Vec2f braking(-kAMax, 0.0f);  // clamp(-v / dt) = -8 -> -2.5
    hal::VelocityCommand c{0.5f, 0.2f, 0, true};

    auto expectBrake = [&](hal::Status status, const hal::VelocityCommand& command, std::uint64_t now) {
        const app::ExternalNominalCommand n = stage.update(status, command, v, now);
        CHECK_FALSE(n.usable);
        CHECK(stage.braking());
        CHECK(n.uNom.x() == braking.x());
        CHECK(n.uNom.y() == 0.0f);
    };
    expectBrake(hal::Status::NotReady, c, 0);
    CHECK(stage.faults().notReady == 1);
    expectBrake(hal::Status::Error, c, 0);
    CHECK(stage.faults().error == 1);
    expectBrake(hal::Status::Invalid, c, 0);
    c.valid = false;
    expectBrake(hal::Status::Ok, c, 0);
    c.valid = true;
    c.vMps = NAN;
    expectBrake(hal::Status::Ok, c, 0);
    c.vMps = 0.5f;
    c.omegaRadps = INFINITY;
    expectBrake(hal::Status::Ok, c, 0);
    CHECK(stage.faults().invalid == 4);
    c.omegaRadps = 0.2f;
    c.timestampUs = 1000;
    expectBrake(hal::Status::Ok, c, 1000 + 250001);  // one microsecond too old
    expectBrake(hal::Status::Stale, c, 1000);
    CHECK(stage.faults().stale == 2);

    // Exactly at the age limit it is still fresh, and a fresh command is used at once.
    const app::ExternalNominalCommand n = stage.update(hal::Status::Ok, c, 0.6f, 1000 + 250000);
    CHECK(n.usable);
    CHECK_FALSE(stage.braking());
    CHECK(n.uNom.x() == doctest::Approx((0.5 - 0.6) / kDt));
    CHECK(n.uNom.y() == doctest::Approx(0.2));
}

TEST_CASE("external nominal in the loop: without barriers the command passes through as v + a dt") {
    Rig rig(externalConfig(safety::BarrierMode::Circular));
    rig.odom.s = reference::State{0.0, 0.0, 0.4, 0.3};
    rig.cmd.set(0.6f, -0.4f, 0);
    CHECK(rig.step() == app::TickOutcome::Filtered);
    CHECK(rig.act.last.velocityMps == doctest::Approx(0.6).epsilon(1e-5));
    CHECK(rig.act.last.omegaRadps == doctest::Approx(-0.4));
    CHECK(rig.loop.lastOutputs().uNom.x() == doctest::Approx((0.6 - 0.4) / kDt));
}

TEST_CASE("external nominal in the loop: the filter's command is the QP optimum closest to the planner's") {
    // An oracle over the rows the filter reports: the brute-force QP's optimum for the same
    // target equals the command, for random states near random obstacles.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> pos(-1.5f, 1.5f);
    std::uniform_real_distribution<float> ang(-3.1f, 3.1f);
    std::uniform_real_distribution<float> spd(0.0f, 1.0f);
    int constrained = 0;
    int solved = 0;
    for (int i = 0; i < 400; ++i) {
        app::LoopConfig config = externalConfig(safety::BarrierMode::Circular);
        const Vec2f centre(2.0f + pos(rng), pos(rng));
        (void)config.obstacles.push(safety::Obstacle{centre, 0.5f, 0.0f});
        Rig rig(config);
        rig.odom.s = reference::State{0.0, 0.0, static_cast<double>(spd(rng)), static_cast<double>(ang(rng) * 0.3f)};
        rig.cmd.set(1.0f, ang(rng) * 0.2f, 0);
        REQUIRE(rig.loop.tick(app::RiskSample{}) == app::TickOutcome::Filtered);
        const safety::FilterOutputs& out = rig.loop.lastOutputs();
        // Inside a barrier already (the paper modes' fallback commands): not a QP result.
        if (out.status != safety::FilterStatus::Ok || out.relaxation != safety::Relaxation::None) continue;
        ++solved;
        oracle::Qp q;
        q.tx = out.uNom.x();
        q.ty = out.uNom.y();
        q.lox = -kAMax;
        q.hix = kAMax;
        q.loy = -kOmegaMax;
        q.hiy = kOmegaMax;
        for (const safety::BarrierReport& b : out.barriers) {
            const double n = std::hypot(static_cast<double>(b.lgH2.x()), static_cast<double>(b.lgH2.y()));
            if (n < 1e-9) continue;
            q.rows.push_back(oracle::Line{b.lgH2.x() / n, b.lgH2.y() / n, b.rhs / n});
        }
        const oracle::Solution s = oracle::solve(q);
        REQUIRE(s.feasible);
        CHECK(out.u.x() == doctest::Approx(s.x).epsilon(1e-3).scale(1.0));
        CHECK(out.u.y() == doctest::Approx(s.y).epsilon(1e-3).scale(1.0));
        constrained += (std::fabs(out.u.x() - out.uNom.x()) + std::fabs(out.u.y() - out.uNom.y())) > 1e-3f ? 1 : 0;
    }
    CHECK(solved > 300);
    CHECK(constrained > 40);  // the barriers did bind in a good share of the cases
}

TEST_CASE("external nominal in the loop: a planner driving straight at an obstacle is kept out of it") {
    for (const safety::BarrierMode mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        CAPTURE(static_cast<int>(mode));
        app::LoopConfig config = externalConfig(mode);
        (void)config.obstacles.push(safety::Obstacle{Vec2f(3.0f, 0.05f), 0.5f, 0.0f});
        (void)config.waypoints.push(Vec2f(8.0f, 0.0f));  // aligns the ellipses
        Rig rig(config);
        double minClearance = 1e9;
        for (int k = 0; k < 150; ++k) {
            rig.cmd.set(1.0f, 0.0f, rig.clock.nowUs_);  // full speed ahead, never turning
            (void)rig.step();
            minClearance = std::min(minClearance, std::hypot(rig.odom.s.x - 3.0, rig.odom.s.y - 0.05) - 0.5);
        }
        CHECK(minClearance >= 0.0);
        // It was a real threat: the planner alone would have hit the obstacle.
        app::LoopConfig unfiltered = config;
        unfiltered.filter.mode = safety::BarrierMode::Nominal;
        Rig blind(unfiltered);
        double blindClearance = 1e9;
        for (int k = 0; k < 150; ++k) {
            blind.cmd.set(1.0f, 0.0f, blind.clock.nowUs_);
            (void)blind.step();
            blindClearance = std::min(blindClearance, std::hypot(blind.odom.s.x - 3.0, blind.odom.s.y - 0.05) - 0.5);
        }
        CHECK(blindClearance < -0.4);
    }
}

TEST_CASE("external nominal in the loop: a stale command brakes within one period and recovers") {
    app::LoopConfig config = externalConfig(safety::BarrierMode::Circular);
    config.external.maxAgeUs = 150000;
    Rig rig(config);
    CHECK(rig.step() == app::TickOutcome::CommandLost);  // no command yet
    CHECK(rig.loop.faults().command.notReady == 1);
    for (int k = 0; k < 20; ++k) {
        rig.cmd.set(0.8f, 0.1f, rig.clock.nowUs_);
        CHECK(rig.step() == app::TickOutcome::Filtered);
    }
    CHECK(rig.odom.s.v == doctest::Approx(0.8).epsilon(1e-3));
    // The planner stops publishing: the command ages 0, 100, 200 ms at the next three ticks.
    CHECK(rig.step() == app::TickOutcome::Filtered);  // 100 ms old: still fresh
    const double vBefore = rig.odom.s.v;
    CHECK(rig.step() == app::TickOutcome::CommandLost);  // 200 ms > 150 ms: the first stale tick brakes
    CHECK(rig.act.last.accelMps2 == doctest::Approx(std::clamp(-vBefore / kDt, -2.5, 2.5)).epsilon(1e-4));
    CHECK(rig.act.last.omegaRadps == 0.0f);
    CHECK(rig.act.last.velocityMps == doctest::Approx(std::max(0.0, vBefore - 2.5 * kDt)).epsilon(1e-4));
    CHECK(rig.loop.faults().command.stale == 1);
    for (int k = 0; k < 5; ++k) CHECK(rig.step() == app::TickOutcome::CommandLost);
    CHECK(std::fabs(rig.odom.s.v) < 1e-4);
    CHECK(rig.loop.faults().command.stale == 6);
    // Commands return: the next tick follows them.
    rig.cmd.set(0.5f, 0.0f, rig.clock.nowUs_);
    CHECK(rig.step() == app::TickOutcome::Filtered);
    CHECK(rig.act.last.velocityMps == doctest::Approx(2.5 * kDt).epsilon(1e-3));  // at a_max toward 0.5
    CHECK(rig.act.last.accelMps2 == doctest::Approx(2.5));
}

TEST_CASE("external nominal in the loop: no command source at all brakes every tick, counted") {
    app::LoopConfig config = externalConfig(safety::BarrierMode::Circular);
    fakes::FakeClock clock;
    fakes::FakeActuator act;
    fakes::ScriptedOdometry odom(clock);
    odom.s = reference::State{0.0, 0.0, 0.5, 0.0};
    app::ControlLoop loop(config, clock, clock, odom, act, nullptr);
    CHECK(loop.tick(app::RiskSample{}) == app::TickOutcome::CommandLost);
    CHECK(act.last.accelMps2 == doctest::Approx(-2.5));
    CHECK(loop.faults().command.notReady == 1);
}
