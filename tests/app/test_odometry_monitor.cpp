// SPDX-License-Identifier: MIT
// OdometryMonitor: the first stage of a tick. Each fault kind is counted, a fault is held for
// recoverTicks good samples, the plausibility bounds match a hand-computed double oracle, and the
// braking speed estimate follows the braking commands.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "earshot/app/odometry_monitor.hpp"

namespace app = earshot::app;

namespace {

constexpr float kAMax = 2.5f;
constexpr float kOmegaMax = 1.0f;

hal::OdomSample sample(float x, float y, float v, float theta, std::uint64_t timestampUs, bool valid = true) {
    hal::OdomSample s;
    s.state = earshot::UnicycleState{x, y, v, theta};
    s.timestampUs = timestampUs;
    s.valid = valid;
    return s;
}

void checkFaults(const app::OdometryFaults& got, const app::OdometryFaults& want) {
    CHECK(got.notReady == want.notReady);
    CHECK(got.invalid == want.invalid);
    CHECK(got.stale == want.stale);
    CHECK(got.error == want.error);
    CHECK(got.implausible == want.implausible);
    CHECK(got.holdTicks == want.holdTicks);
}

}  // namespace

TEST_CASE("each fault kind is counted by itself, and every rejected sample faults the monitor") {
    app::OdometryMonitor m(app::OdometryLimits{}, kAMax, kOmegaMax);
    app::OdometryFaults want;
    const hal::OdomSample s0 = sample(0, 0, 0.5f, 0, 100000);
    CHECK_FALSE(m.faulted());

    auto rejected = [&](hal::Status status, const hal::OdomSample& s, std::uint64_t now) {
        const app::OdometryVerdict v = m.check(status, s, now);
        CHECK_FALSE(v.good);
        CHECK_FALSE(v.usable);
        CHECK(m.faulted());
    };
    rejected(hal::Status::NotReady, s0, 100000);
    ++want.notReady;
    checkFaults(m.faults(), want);
    rejected(hal::Status::Error, s0, 100000);
    ++want.error;
    checkFaults(m.faults(), want);
    rejected(hal::Status::Stale, s0, 100000);
    ++want.stale;
    checkFaults(m.faults(), want);
    rejected(hal::Status::Invalid, s0, 100000);
    ++want.invalid;
    checkFaults(m.faults(), want);
    rejected(hal::Status::Ok, sample(0, 0, 0.5f, 0, 100000, false), 100000);  // the source's flag
    ++want.invalid;
    checkFaults(m.faults(), want);
    for (const float bad : {NAN, INFINITY, -INFINITY}) {
        rejected(hal::Status::Ok, sample(0, 0, 0.5f, bad, 100000), 100000);
        ++want.invalid;
        rejected(hal::Status::Ok, sample(bad, 0, 0.5f, 0, 100000), 100000);
        ++want.invalid;
        rejected(hal::Status::Ok, sample(0, 0, bad, 0, 100000), 100000);
        ++want.invalid;
    }
    checkFaults(m.faults(), want);
    // Older than maxAgeUs (200 ms): stale. Exactly maxAgeUs old is still fresh.
    rejected(hal::Status::Ok, sample(0, 0, 0.5f, 0, 0), 200001);
    ++want.stale;
    checkFaults(m.faults(), want);
    const app::OdometryVerdict fresh = m.check(hal::Status::Ok, sample(0, 0, 0.5f, 0, 100000), 300000);
    CHECK(fresh.good);
    CHECK_FALSE(fresh.usable);  // held: the fault needs 3 good samples in a row
    ++want.holdTicks;
    checkFaults(m.faults(), want);
    // Overrun (the source lost data but returned a sample) is not a fault of the sample.
    const app::OdometryVerdict overrun = m.check(hal::Status::Overrun, sample(0.05f, 0, 0.5f, 0, 200000), 300000);
    CHECK(overrun.good);
    ++want.holdTicks;
    checkFaults(m.faults(), want);
    const app::OdometryVerdict clear = m.check(hal::Status::Ok, sample(0.1f, 0, 0.5f, 0, 300000), 300000);
    CHECK(clear.good);
    CHECK(clear.usable);
    CHECK_FALSE(m.faulted());
    checkFaults(m.faults(), want);
    // A jump beyond the dynamics.
    rejected(hal::Status::Ok, sample(5.0f, 0, 0.5f, 0, 400000), 400000);
    ++want.implausible;
    checkFaults(m.faults(), want);
}

TEST_CASE("a repeated sample is stale after staleTicks ticks, staleTicks below 1 counts as 1") {
    app::OdometryLimits limits;
    limits.maxAgeUs = 10000000;  // the age rule alone never fires here
    limits.staleTicks = 3;
    app::OdometryMonitor m(limits, kAMax, kOmegaMax);
    const hal::OdomSample s = sample(1, 2, 0.3f, 0.1f, 50000);
    CHECK(m.check(hal::Status::Ok, s, 100000).usable);
    CHECK(m.check(hal::Status::Ok, s, 200000).usable);      // repeated once
    CHECK(m.check(hal::Status::Ok, s, 300000).usable);      // twice
    CHECK_FALSE(m.check(hal::Status::Ok, s, 400000).good);  // three times: the source stopped
    CHECK(m.faults().stale == 1u);
    CHECK_FALSE(m.check(hal::Status::Ok, s, 500000).good);
    CHECK(m.faults().stale == 2u);
    CHECK(m.faults().implausible == 0u);

    limits.staleTicks = 0;
    app::OdometryMonitor strict(limits, kAMax, kOmegaMax);
    CHECK(strict.check(hal::Status::Ok, s, 100000).usable);
    CHECK_FALSE(strict.check(hal::Status::Ok, s, 200000).good);  // the first repeat
    CHECK(strict.faults().stale == 1u);
}

TEST_CASE("a fault is held for recoverTicks good samples, a fault during the hold restarts it") {
    for (const int recover : {5, 1, 0, -2}) {
        CAPTURE(recover);
        app::OdometryLimits limits;
        limits.recoverTicks = recover;
        const int needed = recover < 1 ? 1 : recover;
        app::OdometryMonitor m(limits, kAMax, kOmegaMax);
        std::uint64_t t = 0;
        float x = 0.0f;
        auto good = [&]() {
            t += 100000;
            x += 0.03f;
            return m.check(hal::Status::Ok, sample(x, 0, 0.3f, 0, t), t);
        };
        CHECK(good().usable);
        (void)m.check(hal::Status::NotReady, hal::OdomSample{}, t);
        for (int k = 1; k < needed; ++k) {
            const app::OdometryVerdict v = good();
            CHECK(v.good);
            CHECK_FALSE(v.usable);
            CHECK(m.faulted());
        }
        CHECK(m.faults().holdTicks == static_cast<std::uint32_t>(needed - 1));
        if (needed > 2) {
            (void)m.check(hal::Status::Error, hal::OdomSample{}, t);  // restarts the hold
            for (int k = 1; k < needed; ++k) {
                CHECK_FALSE(good().usable);
            }
            CHECK(m.faults().holdTicks == static_cast<std::uint32_t>(2 * (needed - 1)));
        }
        const app::OdometryVerdict back = good();
        CHECK(back.usable);
        CHECK_FALSE(m.faulted());
    }
}

TEST_CASE("plausibility: a jump just inside each bound is accepted, just outside is rejected (double oracle)") {
    // Bounds from the previous sample: |dp| <= |v| dt + aMax dt^2 / 2 + posMargin,
    // |dv| <= aMax dt + velMargin, |dtheta| <= omegaMax dt + headingMargin.
    const app::OdometryLimits limits;
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> uv(-2.0, 2.0), uang(-3.14159, 3.14159), upos(-50.0, 50.0);
    std::uniform_int_distribution<int> udt(1000, 500000);
    int accepted = 0;
    int rejectedCount = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const double v0 = uv(rng);
        const double th0 = uang(rng);
        const double x0 = upos(rng), y0 = upos(rng);
        const int dtUs = udt(rng);
        const double dt = dtUs * 1e-6;
        const double reach = std::fabs(v0) * dt + 0.5 * kAMax * dt * dt + limits.posMarginM;
        const double dvMax = kAMax * dt + limits.velMarginMps;
        const double dthMax = kOmegaMax * dt + limits.headingMarginRad;
        const int which = trial % 3;
        const bool inside = (trial / 3) % 2 == 0;
        const double f = inside ? 0.99 : 1.01;
        double x1 = x0, y1 = y0, v1 = v0, th1 = th0;
        if (which == 0) {
            const double dir = uang(rng);
            x1 += f * reach * std::cos(dir);
            y1 += f * reach * std::sin(dir);
        } else if (which == 1) {
            v1 += (trial % 4 < 2 ? f : -f) * dvMax;
        } else {
            th1 += (trial % 4 < 2 ? f : -f) * dthMax;  // may wrap past +-pi: the angle is compared wrapped
        }
        app::OdometryMonitor m(limits, kAMax, kOmegaMax);
        const std::uint64_t t0 = 1000000;
        REQUIRE(m.check(hal::Status::Ok, sample(float(x0), float(y0), float(v0), float(th0), t0), t0).usable);
        const std::uint64_t t1 = t0 + static_cast<std::uint64_t>(dtUs);
        const app::OdometryVerdict v =
            m.check(hal::Status::Ok, sample(float(x1), float(y1), float(v1), float(th1), t1), t1);
        CAPTURE(trial);
        CAPTURE(which);
        CAPTURE(dtUs);
        CHECK(v.good == inside);
        CHECK(m.faults().implausible == (inside ? 0u : 1u));
        (inside ? accepted : rejectedCount) += 1;
    }
    CHECK(accepted == 1500);
    CHECK(rejectedCount == 1500);
}

TEST_CASE("plausibility: heading compared wrapped, time must advance, the track re-anchors on a jump") {
    const app::OdometryLimits limits;
    {
        app::OdometryMonitor m(limits, kAMax, kOmegaMax);
        REQUIRE(m.check(hal::Status::Ok, sample(0, 0, 0, 3.10f, 100000), 100000).usable);
        // 3.10 -> -3.10 is a turn of 0.083 rad across +-pi: within 0.1 + 0.05.
        CHECK(m.check(hal::Status::Ok, sample(0, 0, 0, -3.10f, 200000), 200000).usable);
        CHECK(m.faults().implausible == 0u);
    }
    {
        app::OdometryMonitor m(limits, kAMax, kOmegaMax);
        REQUIRE(m.check(hal::Status::Ok, sample(0, 0, 0, 0, 200000), 200000).usable);
        CHECK_FALSE(m.check(hal::Status::Ok, sample(0, 0, 0, 0, 150000), 200000).good);  // time went back
        CHECK(m.faults().implausible == 1u);
    }
    {
        app::OdometryMonitor m(limits, kAMax, kOmegaMax);
        REQUIRE(m.check(hal::Status::Ok, sample(0, 0, 0, 0, 100000), 100000).usable);
        CHECK_FALSE(m.check(hal::Status::Ok, sample(3, 0, 0, 0, 200000), 200000).good);
        // Consistent with the jumped sample: good (held), not a second jump.
        CHECK(m.check(hal::Status::Ok, sample(3, 0, 0, 0, 300000), 300000).good);
        CHECK(m.faults().implausible == 1u);
    }
}

TEST_CASE("braking speed: the sample's own when good, else the estimate that follows the braking commands") {
    app::OdometryMonitor m(app::OdometryLimits{}, kAMax, kOmegaMax);
    const hal::OdomSample s = sample(0, 0, 0.8f, 0, 100000);
    const app::OdometryVerdict ok = m.check(hal::Status::Ok, s, 100000);
    REQUIRE(ok.usable);
    const app::OdometryVerdict lost = m.check(hal::Status::NotReady, hal::OdomSample{}, 200000);
    REQUIRE_FALSE(lost.good);
    CHECK(m.brakingSpeed(hal::OdomSample{}, lost) == 0.8f);  // the last usable sample's speed
    m.followBraking(0.8f, -2.5f, 0.1f);
    CHECK(static_cast<double>(m.brakingSpeed(hal::OdomSample{}, lost)) == doctest::Approx(0.55).epsilon(1e-6));
    m.followBraking(0.55f, -2.5f, 0.1f);
    CHECK(static_cast<double>(m.brakingSpeed(hal::OdomSample{}, lost)) == doctest::Approx(0.30).epsilon(1e-6));
    // A good sample during the hold: its own speed, not the estimate.
    const app::OdometryVerdict held = m.check(hal::Status::Ok, sample(0.1f, 0, 0.2f, 0, 300000), 300000);
    REQUIRE(held.good);
    REQUIRE_FALSE(held.usable);
    CHECK(m.brakingSpeed(sample(0.1f, 0, 0.2f, 0, 300000), held) == 0.2f);
    // A speed that is not finite gives an estimate of 0: a lost sensor never means reversing.
    m.followBraking(NAN, -2.5f, 0.1f);
    CHECK(m.brakingSpeed(hal::OdomSample{}, lost) == 0.0f);
    m.followBraking(INFINITY, -2.5f, 0.1f);
    CHECK(m.brakingSpeed(hal::OdomSample{}, lost) == 0.0f);
}

TEST_CASE("each rejected sample counts exactly once, under its own kind") {
    app::OdometryMonitor m(app::OdometryLimits{}, kAMax, kOmegaMax);
    // (The counters saturate through math::saturatingAdd, tested in tests/core/math.)
    for (int k = 0; k < 1000; ++k) {
        (void)m.check(hal::Status::Error, hal::OdomSample{}, 0);
    }
    CHECK(m.faults().error == 1000u);
    CHECK(m.faults().notReady == 0u);
}
