// SPDX-License-Identifier: MIT
// Control-loop fault handling (docs/reliability.md), driven through fake ports. Oracles are
// independent of the loop: a double-precision RK4 unicycle for the plant, brute-force barrier
// values for obstacle selection, hand-computed braking commands.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "earshot/app/audio_risk.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "fakes/fake_actuator.hpp"
#include "fakes/fake_clock.hpp"
#include "fakes/scripted_audio.hpp"
#include "fakes/scripted_odometry.hpp"
#include "unicycle_reference.hpp"

namespace app = earshot::app;
namespace safety = earshot::safety;
using earshot::Vec2f;

namespace {

constexpr double kDt = 0.1;
constexpr std::uint64_t kPeriodUs = 100000;

using fakes::FakeActuator;
using fakes::FakeClock;
using fakes::ScriptedAudio;
using fakes::ScriptedOdometry;
using fakes::SteppingClock;

/// Advances the reference plant by one period under the command just written.
void advance(reference::State& s, const hal::ActuatorCommand& c) {
    for (int j = 0; j < 100; ++j) {
        s = reference::rk4Step(s, c.accelMps2, c.omegaRadps, kDt / 100);
    }
}

app::LoopConfig baseConfig() {
    app::LoopConfig c;
    c.filter.mode = safety::BarrierMode::Circular;
    (void)c.waypoints.push(Vec2f(20.0f, 0.0f));
    c.odometry.maxAgeUs = 2 * kPeriodUs;
    return c;
}

/// One loop over fake ports, its odometry read from the reference plant started at `start`.
struct Rig {
    explicit Rig(const app::LoopConfig& config, const reference::State& start = {})
        : odom(clock), loop(config, clock, clock, odom, act, nullptr) {
        odom.s = start;
    }
    FakeClock clock;
    FakeActuator act;
    ScriptedOdometry odom;
    app::ControlLoop loop;
};

/// Runs one tick and the plant; returns the outcome.
app::TickOutcome step(app::ControlLoop& loop, FakeClock& clock, ScriptedOdometry& odom, FakeActuator& act,
                      const app::RiskSample& risk = {}) {
    const app::TickOutcome out = loop.tick(risk);
    advance(odom.s, act.last);
    clock.nowUs_ += kPeriodUs;
    return out;
}

double brakeAccel(double v) { return std::clamp(-v / kDt, -2.5, 2.5); }

/// One tick with audio: `samples` new samples arrive (and `missing` are reported lost), the
/// stage's sample (z and fault flag, as AudioRisk::update() returns it) goes to the loop as is,
/// the plant advances. Returns z; `faultedTicks` counts the samples that came flagged.
auto audioTicker(Rig& rig, ScriptedAudio& source, app::AudioRisk<earshot::audio::RobustDetector>& stage,
                 std::uint32_t& faultedTicks) {
    return [&rig, &source, &stage, &faultedTicks](int samples, int missing) {
        source.pending += samples;
        source.pendingMissing = missing;
        const app::RiskSample sample = stage.update();
        CHECK(sample.faulted == stage.faulted());
        faultedTicks += sample.faulted ? 1u : 0u;
        (void)step(rig.loop, rig.clock, rig.odom, rig.act, sample);
        return sample.z;
    };
}

}  // namespace

TEST_CASE("NaN and Inf odometry: brake within the bounds, no steering, held for 3 good ticks") {
    for (const float bad : {NAN, INFINITY, -INFINITY}) {
        Rig rig(baseConfig(), {0.0, 0.0, 0.5, 0.2});
        auto& [clock, act, odom, loop] = rig;
        for (int k = 0; k < 5; ++k) {
            REQUIRE(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
        }
        odom.poison = true;
        odom.poisonValue = bad;
        const double v0 = odom.s.v;  // the last good speed is the one the loop saw a tick ago
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(loop.faults().odometry.invalid == 1);
        CHECK(act.last.omegaRadps == 0.0f);
        CHECK(act.last.velocityMps == 0.0f);
        CHECK(std::fabs(act.last.accelMps2) <= 2.5f);
        CHECK(std::isfinite(act.last.accelMps2));
        CHECK(act.last.accelMps2 < 0.0f);
        INFO("v before the fault " << v0);
        odom.poison = false;
        // Valid data again: braked through 2 ticks (the hold), filtered on the 3rd.
        const double vHold = odom.s.v;
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(static_cast<double>(act.last.accelMps2) == doctest::Approx(brakeAccel(vHold)).epsilon(1e-4));
        CHECK(loop.odomFaulted());
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
        CHECK_FALSE(loop.odomFaulted());
        CHECK(loop.faults().odometry.holdTicks == 2);
        // A fault in the middle of the hold restarts it.
        odom.poison = true;
        (void)step(loop, clock, odom, act);
        odom.poison = false;
        (void)step(loop, clock, odom, act);
        odom.poison = true;
        (void)step(loop, clock, odom, act);
        odom.poison = false;
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
        CHECK(loop.faults().odometry.invalid == 3);
    }
}

TEST_CASE("lost odometry: the braking estimate follows the commands, so the robot stops and never reverses") {
    Rig rig(baseConfig(), {0.0, 0.0, 0.5, 0.0});
    auto& [clock, act, odom, loop] = rig;
    for (int k = 0; k < 3; ++k) {
        (void)step(loop, clock, odom, act);
    }
    const double vSeen = odom.s.v;  // what the next read would report
    odom.status = hal::Status::NotReady;
    (void)step(loop, clock, odom, act);  // this tick still has the previous sample's speed
    double minV = 1e9;
    for (int k = 0; k < 30; ++k) {
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(act.last.omegaRadps == 0.0f);
        minV = std::min(minV, odom.s.v);
    }
    INFO("speed before the loss " << vSeen);
    CHECK(minV >= -1e-6);                // never backwards
    CHECK(std::fabs(odom.s.v) <= 1e-6);  // stopped
    CHECK(act.last.accelMps2 == 0.0f);   // and holds still
    CHECK(loop.faults().odometry.notReady == 31);
}

TEST_CASE("implausible odometry (jumps beyond the dynamics) is rejected and counted, real motion never is") {
    SUBCASE("every motion the plant can make within the input bounds is accepted") {
        Rig rig(baseConfig());
        auto& [clock, act, odom, loop] = rig;
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> ua(-2.5, 2.5), uw(-1.0, 1.0);
        odom.s = {0, 0, 0.3, 0};
        for (int k = 0; k < 2000; ++k) {
            (void)loop.tick({0.0f});
            // Bang-bang commands at the bounds (harder than the loop's own), speed kept in +-2 m/s.
            double a = (k / 7) % 2 == 0 ? 2.5 : -2.5;
            if (std::fabs(odom.s.v) > 2.0) a = -std::copysign(2.5, odom.s.v);
            hal::ActuatorCommand c{static_cast<float>(a), (k / 5) % 2 == 0 ? 1.0f : -1.0f, 0, 0};
            (void)ua(rng);
            (void)uw(rng);
            advance(odom.s, c);
            clock.nowUs_ += kPeriodUs;
        }
        CHECK(loop.faults().odometry.implausible == 0);
        CHECK(loop.faults().odometry.stale == 0);
    }
    SUBCASE("position, speed and heading jumps") {
        struct Jump {
            float dx, dv, dth;
        };
        // Bounds at v = 0.5, dt = 0.1: |dp| <= 0.05 + 0.0125 + 0.05, |dv| <= 0.25 + 0.1,
        // |dtheta| <= 0.1 + 0.05. Each jump is just outside (the true motion adds to it).
        for (const Jump j : {Jump{0.3f, 0, 0}, Jump{0, 0.6f, 0}, Jump{0, 0, 0.4f}, Jump{-0.3f, 0, 0}}) {
            Rig rig(baseConfig(), {0, 0, 0.5, 0});
            auto& [clock, act, odom, loop] = rig;
            for (int k = 0; k < 3; ++k) {
                REQUIRE(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
            }
            odom.dx = j.dx;
            odom.dv = j.dv;
            odom.dth = j.dth;
            CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
            CHECK(loop.faults().odometry.implausible == 1);
            CHECK(act.last.omegaRadps == 0.0f);
            // The offset persists (a re-localisation): the new track is accepted after 3 good samples.
            CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
            CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
            CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
            CHECK(loop.faults().odometry.implausible == 1);
        }
    }
    SUBCASE("a one-sample spike costs two rejected samples and the hold") {
        Rig rig(baseConfig(), {0, 0, 0.4, 0});
        auto& [clock, act, odom, loop] = rig;
        for (int k = 0; k < 3; ++k) {
            (void)step(loop, clock, odom, act);
        }
        odom.dx = 5.0f;
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        odom.dx = 0.0f;
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);  // back: a jump again
        CHECK(loop.faults().odometry.implausible == 2);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
        CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
    }
}

TEST_CASE("stale odometry: no new sample for 3 ticks brakes, fresh samples clear it after the hold") {
    app::LoopConfig cfg = baseConfig();
    cfg.odometry.maxAgeUs = 10 * kPeriodUs;  // the age test alone would not fire: the tick count must
    Rig rig(cfg, {0, 0, 0.3, 0});
    auto& [clock, act, odom, loop] = rig;
    REQUIRE(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
    odom.freeze = true;
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);  // 1 tick without an update
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);  // 2
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);    // 3: stale
    CHECK(loop.faults().odometry.stale == 1);
    CHECK(act.last.omegaRadps == 0.0f);
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
    CHECK(loop.faults().odometry.stale == 2);
    odom.freeze = false;
    // The robot moved while braking blind (the plant kept integrating): still plausible.
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Braked);
    CHECK(step(loop, clock, odom, act) == app::TickOutcome::Filtered);
    CHECK(loop.faults().odometry.implausible == 0);
}

TEST_CASE("audio that stops: after 3 silent ticks z = 1, flagged, counted by the loop, it recovers") {
    ScriptedAudio source;
    earshot::audio::RobustDetector detector;
    app::AudioRisk<earshot::audio::RobustDetector> stage(source, detector);
    app::LoopConfig cfg = baseConfig();
    REQUIRE(cfg.obstacles.push({Vec2f(3.0f, 0.0f), 0.4f, 0.3f}));
    Rig rig(cfg, {0, 0, 0.0, 0});
    auto& [clock, act, odom, loop] = rig;
    std::uint32_t faultedTicks = 0;
    auto tickWithAudio = audioTicker(rig, source, stage, faultedTicks);
    for (int k = 0; k < 20; ++k) {
        CHECK(tickWithAudio(1600, 0) == 0.0f);  // quiet noise: no jackhammer
    }
    CHECK_FALSE(stage.faulted());
    CHECK(tickWithAudio(0, 0) == 0.0f);  // 1 silent tick
    CHECK(tickWithAudio(0, 0) == 0.0f);  // 2
    CHECK(tickWithAudio(0, 0) == 1.0f);  // 3: the audio has stopped: assume risk
    CHECK(stage.stalled());
    CHECK(loop.faults().risk.audioFault == 1);
    CHECK(loop.lastRisk() == 1.0f);
    CHECK(static_cast<double>(loop.lastOutputs().barriers[0].semiMinorM) == doctest::Approx(0.7));
    for (int k = 0; k < 5; ++k) {
        CHECK(tickWithAudio(0, 0) == 1.0f);
    }
    CHECK(loop.faults().risk.audioFault == 6);
    CHECK(stage.faults().stallTicks == 6);
    CHECK(tickWithAudio(1600, 0) == 0.0f);  // samples again
    CHECK_FALSE(stage.faulted());
    CHECK(loop.faults().risk.audioFault == 6);
    CHECK(faultedTicks == 6);  // every stalled tick reached the loop flagged, no other did
    CHECK(loop.faults().risk.riskInvalid == 0);
}

TEST_CASE("audio that loses samples beyond the fault timeout: the detector's fail-safe holds z = 1, surfaced") {
    ScriptedAudio source;
    earshot::audio::RobustDetector detector;  // fault timeout 100 ms, recovery 500 ms
    app::AudioRisk<earshot::audio::RobustDetector> stage(source, detector);
    Rig rig(baseConfig());
    auto& [clock, act, odom, loop] = rig;
    std::uint32_t faultedTicks = 0;
    auto tickWithAudio = audioTicker(rig, source, stage, faultedTicks);
    for (int k = 0; k < 10; ++k) {
        (void)tickWithAudio(1600, 0);
    }
    CHECK(loop.faults().risk.audioFault == 0);
    CHECK(tickWithAudio(0, 1600) == 1.0f);  // 100 ms lost: the fail-safe latches
    CHECK(stage.faulted());
    CHECK_FALSE(stage.stalled());
    CHECK(loop.faults().risk.audioFault == 1);
    CHECK(loop.lastRisk() == 1.0f);
    CHECK(detector.faultCount() > 0u);
    int cleared = -1;
    for (int k = 0; k < 10; ++k) {
        if (tickWithAudio(1600, 0) == 0.0f && cleared < 0) {
            cleared = k;
        }
    }
    INFO("z back to 0 after " << cleared + 1 << " ticks of valid audio");
    CHECK(cleared >= 4);  // not before the 500 ms recovery time
    CHECK(cleared <= 6);
    CHECK_FALSE(stage.faulted());
    // The loop counted exactly the ticks the fail-safe held, through AudioRisk::update().
    CHECK(faultedTicks >= 1u);
    CHECK(loop.faults().risk.audioFault == faultedTicks);
    CHECK(stage.faults().failSafeTicks == faultedTicks);
}

TEST_CASE("overrun ticks are counted from the execution clock") {
    FakeClock clock;
    SteppingClock exec;
    FakeActuator act;
    ScriptedOdometry odom(clock);
    app::ControlLoop loop(baseConfig(), clock, exec, odom, act, nullptr);
    exec.stepUs = 40000;  // a tick appears to take 40 ms of a 100 ms period
    for (int k = 0; k < 5; ++k) {
        (void)step(loop, clock, odom, act);
    }
    CHECK(loop.stats().overruns == 0);
    exec.stepUs = 150000;  // 150 ms: over the period
    for (int k = 0; k < 3; ++k) {
        (void)step(loop, clock, odom, act);
    }
    CHECK(loop.stats().overruns == 3);
    CHECK(loop.stats().execution.maxUs() == 150000u);
    CHECK(loop.stats().execution.count() == 8u);
}

TEST_CASE("an infeasible QP at loop level: documented fallback (least-critical rows dropped), counted") {
    app::LoopConfig cfg = baseConfig();
    REQUIRE(cfg.obstacles.push({Vec2f(1.0f, 0.0f), 0.4f, 0.5f}));
    // Closing, then the margin jumps to 0.9 m: robot inside it.
    Rig rig(cfg, {0.35, 0.0, 0.5, 0.0});
    auto& [clock, act, odom, loop] = rig;
    (void)loop.tick({1.0f});
    CHECK(loop.lastOutputs().status == safety::FilterStatus::Infeasible);
    CHECK(loop.faults().filter.infeasible == 1);
    CHECK(std::isfinite(act.last.accelMps2));
    CHECK(std::fabs(act.last.accelMps2) <= 2.5f);
    CHECK(std::fabs(act.last.omegaRadps) <= 1.0f);
    // With the relaxation chain the same tick is feasible (inflation scaled back), not counted.
    cfg.filter.relax = true;
    app::ControlLoop relaxed(cfg, clock, clock, odom, act, nullptr);
    (void)relaxed.tick({1.0f});
    CHECK(relaxed.lastOutputs().status == safety::FilterStatus::Ok);
    CHECK(relaxed.faults().filter.infeasible == 0);
}

TEST_CASE("more obstacles than capacity: the most critical by barrier value are kept, the rest counted") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> ux(1.0f, 19.0f), uy(-3.0f, 3.0f), ur(0.1f, 0.3f);
    app::LoopConfig cfg = baseConfig();
    cfg.filter.relax = true;
    for (int i = 0; i < 48; ++i) {
        float y = uy(rng);
        if (std::fabs(y) < 0.6f) y = y < 0 ? y - 0.6f : y + 0.6f;  // leave a lane along y = 0
        REQUIRE(cfg.obstacles.push({Vec2f(ux(rng), y), ur(rng), 0.1f}));
    }
    const int worldCount = cfg.obstacles.size();
    Rig rig(cfg, {0, 0, 0, 0});
    auto& [clock, act, odom, loop] = rig;
    double minClearance = 1e9;
    int checkedTicks = 0;
    for (int k = 0; k < 600 && loop.tracker().index() < 1; ++k) {
        const float z = (k / 20) % 2 == 0 ? 0.0f : 1.0f;
        const auto outcome = loop.tick({z});
        if (outcome == app::TickOutcome::GoalReached) break;
        const auto& out = loop.lastOutputs();
        // Brute force in double: h1 of every world obstacle at the state the loop saw.
        std::vector<double> h1;
        for (const safety::Obstacle& o : cfg.obstacles) {
            const double rr = o.radiusM + o.dBaseM * z;
            const double dx = odom.sample.state.x - o.center.x(), dy = odom.sample.state.y - o.center.y();
            h1.push_back((dx * dx + dy * dy) / (rr * rr) - 1.0);
        }
        std::sort(h1.begin(), h1.end());
        REQUIRE(out.barriers.size() == safety::kMaxObstacles);
        std::vector<double> kept;
        for (const auto& b : out.barriers) kept.push_back(b.h1);
        std::sort(kept.begin(), kept.end());
        for (int b = 0; b < safety::kMaxObstacles; ++b) {
            CHECK(kept[static_cast<std::size_t>(b)] == doctest::Approx(h1[static_cast<std::size_t>(b)]).epsilon(1e-4));
        }
        CHECK(loop.filterStage().droppedObstacles() == worldCount - safety::kMaxObstacles);
        ++checkedTicks;
        for (int j = 0; j < 100; ++j) {
            odom.s = reference::rk4Step(odom.s, act.last.accelMps2, act.last.omegaRadps, kDt / 100);
            for (const safety::Obstacle& o : cfg.obstacles) {
                minClearance =
                    std::min(minClearance, std::hypot(odom.s.x - o.center.x(), odom.s.y - o.center.y()) - o.radiusM);
            }
        }
        clock.nowUs_ += kPeriodUs;
    }
    MESSAGE("ticks " << checkedTicks << ", closest approach to a physical radius " << minClearance << " m");
    CHECK(loop.faults().filter.obstaclesDropped == static_cast<std::uint32_t>(checkedTicks));
    CHECK(checkedTicks > 50);
    CHECK(minClearance > 0.0);
}

TEST_CASE("start inside an inflated margin (loop level): the robot moves away, never toward, never inside r") {
    for (const auto mode : {safety::BarrierMode::Circular, safety::BarrierMode::Elliptical}) {
        for (const double startAngle : {0.3, 2.0, -2.6}) {
            app::LoopConfig cfg = baseConfig();
            cfg.filter.mode = mode;
            cfg.filter.relax = true;
            REQUIRE(cfg.obstacles.push({Vec2f(5.0f, 0.0f), 0.4f, 0.4f}));
            // 0.6 m from the centre: outside r = 0.4, inside r + d = 0.8; heading at the obstacle.
            Rig rig(cfg, {5.0 + 0.6 * std::cos(startAngle), 0.6 * std::sin(startAngle), 0.0, startAngle + M_PI});
            auto& [clock, act, odom, loop] = rig;
            double minDist = 1e9;
            double d0 = 0.6;
            double maxApproach = 0.0;
            bool inside = true;
            for (int k = 0; k < 100; ++k) {
                (void)loop.tick({1.0f});
                CHECK(loop.lastOutputs().status != safety::FilterStatus::InvalidInput);
                for (int j = 0; j < 100; ++j) {
                    odom.s = reference::rk4Step(odom.s, act.last.accelMps2, act.last.omegaRadps, kDt / 100);
                    const double d = std::hypot(odom.s.x - 5.0, odom.s.y);
                    minDist = std::min(minDist, d);
                    if (inside) maxApproach = std::max(maxApproach, d0 - d);  // toward the centre
                    if (d >= 0.8) inside = false;
                }
                clock.nowUs_ += kPeriodUs;
            }
            INFO("mode " << static_cast<int>(mode) << " start angle " << startAngle);
            CHECK(minDist > 0.4);        // never inside the physical radius
            CHECK(maxApproach <= 1e-3);  // starting at rest: never toward it while inside
        }
    }
}
