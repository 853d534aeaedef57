// SPDX-License-Identifier: MIT
// The latency-compensating estimate against a double-precision reference: prediction under the
// recorded commands (acceleration and lagging velocity drives), noise averaging at the rate a
// fixed-gain observer gives, and the integrated speed set-point.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earshot/app/state_estimator.hpp"
#include "earshot/math/scalar.hpp"

namespace app = earshot::app;
namespace safety = earshot::safety;
using earshot::UnicycleState;

namespace {

struct RefState {
    double x = 0, y = 0, v = 0, theta = 0, omega = 0;
};

/// Fine-step double-precision integration of one held command (1 us steps, midpoint).
void referenceStep(RefState& s, const hal::ActuatorCommand& c, double durationS, bool velocityDrive, double lagS) {
    const int n = static_cast<int>(std::llround(durationS * 1e6));
    const double h = durationS / n;
    const double follow = lagS > 0.0 ? 1.0 - std::exp(-h / lagS) : 1.0;
    for (int i = 0; i < n; ++i) {
        double v1 = 0, w1 = 0;
        if (velocityDrive) {
            v1 = s.v + follow * (c.velocityMps - s.v);
            w1 = s.omega + follow * (c.omegaRadps - s.omega);
        } else {
            v1 = s.v + c.accelMps2 * h;
            w1 = c.omegaRadps;
        }
        const double th1 = s.theta + 0.5 * (s.omega + w1) * h;
        s.x += 0.5 * (s.v + v1) * std::cos(0.5 * (s.theta + th1)) * h;
        s.y += 0.5 * (s.v + v1) * std::sin(0.5 * (s.theta + th1)) * h;
        s.theta = th1;
        s.v = v1;
        s.omega = w1;
    }
}

hal::OdomSample sampleOf(const RefState& s, std::uint64_t tUs) {
    hal::OdomSample o;
    o.state = UnicycleState{static_cast<float>(s.x), static_cast<float>(s.y), static_cast<float>(s.v),
                            static_cast<float>(std::remainder(s.theta, 2.0 * M_PI))};
    o.timestampUs = tUs;
    o.valid = true;
    return o;
}

double angleError(double a, double b) { return std::fabs(std::remainder(a - b, 2.0 * M_PI)); }

void checkPrediction(bool velocityDrive, double lagS) {
    std::mt19937_64 rng(velocityDrive ? 11 : 12);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    app::EstimatorConfig cfg;
    cfg.enabled = true;
    cfg.drive = velocityDrive ? safety::DriveResponse::Velocity : safety::DriveResponse::Acceleration;
    cfg.lagS = static_cast<float>(lagS);
    for (int trial = 0; trial < 50; ++trial) {
        app::StateEstimator est(cfg);
        RefState truth;
        truth.v = 0.5 + 0.3 * u(rng);
        truth.theta = M_PI * u(rng);
        const std::uint64_t periodUs = 50000;
        // 12 ticks of commands (the ring of 8 wraps); the sample is up to 2.5 periods old, so
        // the prediction crosses up to three command changes.
        const int ticks = 12;
        const std::uint64_t nowUs = ticks * periodUs;
        const std::uint64_t latencyUs = 10000 + static_cast<std::uint64_t>(57500 * (1.0 + u(rng)));
        const std::uint64_t sampleUs = nowUs - latencyUs;
        RefState atSample;
        bool sampled = false;
        for (int k = 0; k < ticks; ++k) {
            hal::ActuatorCommand c;
            c.accelMps2 = static_cast<float>(2.0 * u(rng));
            c.omegaRadps = static_cast<float>(u(rng));
            c.velocityMps = static_cast<float>(truth.v + 0.2 * u(rng));
            const std::uint64_t begin = k * periodUs;
            const std::uint64_t end = begin + periodUs;
            est.noteCommand(c, begin);
            if (!sampled && sampleUs >= begin && sampleUs < end) {
                referenceStep(truth, c, (sampleUs - begin) * 1e-6, velocityDrive, lagS);
                atSample = truth;
                sampled = true;
                referenceStep(truth, c, (end - sampleUs) * 1e-6, velocityDrive, lagS);
            } else {
                referenceStep(truth, c, periodUs * 1e-6, velocityDrive, lagS);
            }
        }
        REQUIRE(sampled);
        hal::OdomSample sample = sampleOf(atSample, sampleUs);
        float omega = static_cast<float>(atSample.omega);
        const UnicycleState p = est.predict(sample.state, omega, sampleUs, nowUs);
        const double error = std::hypot(p.x - truth.x, p.y - truth.y);
        CHECK(error < 3e-4);
        CHECK(std::fabs(p.v - truth.v) < 2e-4);
        CHECK(angleError(p.theta, truth.theta) < 2e-4);
        // The stale sample alone is off by about v * latency: the prediction is what removes it.
        CHECK(error < 0.1 * std::hypot(atSample.x - truth.x, atSample.y - truth.y));
    }
}

}  // namespace

TEST_CASE("state estimator: off passes the sample through") {
    app::StateEstimator est(app::EstimatorConfig{});
    hal::OdomSample s;
    s.state = UnicycleState{1.0f, 2.0f, 0.3f, 0.5f};
    s.timestampUs = 10;
    hal::ActuatorCommand c;
    c.accelMps2 = 1.0f;
    est.noteCommand(c, 0);
    const UnicycleState out = est.update(s, 100000);
    CHECK(out.x == 1.0f);
    CHECK(out.y == 2.0f);
    CHECK(out.v == 0.3f);
    CHECK(out.theta == 0.5f);
    CHECK(est.speedCommand(0.3f, 1.0f, 0.1f, 2.5f) == doctest::Approx(0.4f));
}

TEST_CASE("state estimator: prediction over the latency matches the reference (acceleration drive)") {
    checkPrediction(false, 0.0);
}

TEST_CASE("state estimator: prediction over the latency matches the reference (lagging velocity drive)") {
    checkPrediction(true, 0.08);
    checkPrediction(true, 0.0);
}

TEST_CASE("state estimator: a fixed gain averages white noise to sigma sqrt(K / (2 - K))") {
    const float gain = 0.5f;
    app::EstimatorConfig cfg;
    cfg.enabled = true;
    cfg.positionGain = gain;
    cfg.headingGain = gain;
    cfg.speedGain = gain;
    app::StateEstimator est(cfg);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    const double sigmaP = 0.02, sigmaV = 0.05, sigmaTh = 0.02;
    // A robot standing still: the estimate's error is the averaged noise.
    double sx = 0, sv = 0, sth = 0;
    int n = 0;
    for (int k = 0; k < 20000; ++k) {
        hal::ActuatorCommand c{};
        est.noteCommand(c, static_cast<std::uint64_t>(k) * 100000u);
        hal::OdomSample s;
        s.state = UnicycleState{static_cast<float>(sigmaP * noise(rng)), static_cast<float>(sigmaP * noise(rng)),
                                static_cast<float>(sigmaV * noise(rng)), static_cast<float>(sigmaTh * noise(rng))};
        s.timestampUs = static_cast<std::uint64_t>(k + 1) * 100000u;
        s.valid = true;
        const UnicycleState e = est.update(s, s.timestampUs);
        if (k > 100) {
            sx += e.x * e.x;
            sv += e.v * e.v;
            sth += e.theta * e.theta;
            ++n;
        }
    }
    const double expected = std::sqrt(gain / (2.0 - gain));
    CHECK(std::sqrt(sx / n) / sigmaP == doctest::Approx(expected).epsilon(0.05));
    CHECK(std::sqrt(sth / n) / sigmaTh == doctest::Approx(expected).epsilon(0.05));
    CHECK(std::sqrt(sv / n) / sigmaV == doctest::Approx(expected).epsilon(0.05));
}

TEST_CASE("state estimator: the velocity set-point integrates a and stays near the estimate") {
    app::EstimatorConfig cfg;
    cfg.enabled = true;
    cfg.drive = safety::DriveResponse::Velocity;
    cfg.lagS = 0.0f;  // no lead: the command is the set-point
    cfg.setpointWindowMps = 0.3f;
    app::StateEstimator est(cfg);
    // The measured speed lags (1.0 stays): the set-point still falls a dt per tick ...
    CHECK(est.speedCommand(1.0f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.9f));
    CHECK(est.speedCommand(1.0f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.8f));
    CHECK(est.speedCommand(1.0f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.7f));
    // ... but restarts within the window 0.3 of the estimate (no wind-up).
    for (int k = 0; k < 10; ++k) {
        CHECK(est.speedCommand(1.0f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.6f));
    }
    // A non-finite acceleration brakes at aMax.
    CHECK(est.speedCommand(1.0f, std::nanf(""), 0.1f, 2.5f) == doctest::Approx(0.7f - 0.25f));
}

TEST_CASE("state estimator: the set-point never reverses where v + a dt does not, and restarts on braking") {
    app::EstimatorConfig cfg;
    cfg.enabled = true;
    cfg.drive = safety::DriveResponse::Velocity;
    cfg.setpointWindowMps = 0.2f;
    app::StateEstimator est(cfg);
    (void)est.speedCommand(0.15f, -1.0f, 0.1f, 1.0f);  // 0.05
    // The drive lags (still 0.15 m/s): the integrated set-point would go to -0.05; v + a dt = 0.05.
    CHECK(est.speedCommand(0.15f, -1.0f, 0.1f, 1.0f) == 0.0f);
    // A braking tick restarts the set-point from its command; the next tick integrates from it,
    // restarted within the window of the estimate 0.3.
    est.restartSetpoint(0.0f);
    CHECK(est.speedCommand(0.3f, 0.5f, 0.1f, 1.0f) == doctest::Approx(0.15f));
    // With a lag the lead of a hard braking tick would ask for reverse: the command stops at zero,
    // and so does one for a non-finite acceleration.
    app::EstimatorConfig lagging = cfg;
    lagging.lagS = 0.15f;
    app::StateEstimator led(lagging);
    led.restartSetpoint(0.2f);
    CHECK(led.speedCommand(0.2f, -1.0f, 0.1f, 1.0f) == 0.0f);  // v + a dt = 0.1, the lead 0.2 - 0.1 / 0.49
    CHECK(led.speedCommand(0.1f, std::nanf(""), 0.1f, 1.0f) == 0.0f);
    // A zero window is the plain command.
    cfg.setpointWindowMps = 0.0f;
    app::StateEstimator plain(cfg);
    CHECK(plain.speedCommand(0.5f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.4f));
    CHECK(plain.speedCommand(0.5f, -1.0f, 0.1f, 2.5f) == doctest::Approx(0.4f));
}

TEST_CASE("state estimator: the led command brings a lagging drive onto the set-point at every tick's end") {
    // A double-precision first-order lag driven with the commands, on random lags, periods and
    // accelerations: it ends every tick at the set-point (to float rounding), where the plain
    // set-point leaves it trailing by up to about tau * a.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    double worstLed = 0.0, worstPlain = 0.0;
    for (int n = 0; n < 300; ++n) {
        const double tau = 0.005 + 0.145 * u01(rng);
        const double dt = 0.01 + 0.09 * u01(rng);
        const double aMax = 0.5 + 2.5 * u01(rng);
        app::EstimatorConfig cfg;
        cfg.enabled = true;
        cfg.drive = safety::DriveResponse::Velocity;
        cfg.lagS = static_cast<float>(tau);
        cfg.setpointWindowMps = static_cast<float>(2.0 * aMax * dt);
        app::StateEstimator led(cfg);
        led.restartSetpoint(1.5f);
        double drive = 1.5, plainDrive = 1.5, plainSetpoint = 1.5;
        const double decay = std::exp(-dt / tau);
        for (int k = 0; k < 60; ++k) {
            // Speeds stay within [1, 3] m/s, where the lead (below a_max (tau + dt)) never reaches zero.
            const double a = std::clamp((2.0 * u01(rng) - 1.0) * aMax, (1.0 - drive) / dt, (3.0 - drive) / dt);
            // Every other tick coasts (a = 0): the command is then the set-point itself.
            const bool coast = k % 2 == 1;
            const double setpointBefore = drive;  // where the drive should be at this tick's start
            const float command = led.speedCommand(static_cast<float>(drive), coast ? 0.0f : static_cast<float>(a),
                                                   static_cast<float>(dt), static_cast<float>(aMax));
            if (coast) {
                worstLed = std::max(worstLed, std::fabs(static_cast<double>(command) - setpointBefore));
            }
            drive = command + (drive - command) * decay;
            const double ap = coast ? 0.0 : a;
            plainSetpoint = plainSetpoint + ap * dt;
            plainDrive = plainSetpoint + (plainDrive - plainSetpoint) * decay;
            worstPlain = std::max(worstPlain, std::fabs(plainDrive - plainSetpoint) / (aMax * tau));
        }
    }
    CHECK(worstLed < 2e-4);
    CHECK(worstPlain > 0.3);  // without the lead the drive trails by a good part of tau * a
}

TEST_CASE("math::expNeg against the double-precision exponential") {
    double worstAbs = 0.0, worstRel = 0.0;
    for (int i = 0; i <= 100000; ++i) {
        const float x = 88.0f * static_cast<float>(i) * static_cast<float>(i) / 1e10f;
        const double ref = std::exp(-static_cast<double>(x));
        const double got = earshot::math::expNeg(x);
        worstAbs = std::max(worstAbs, std::fabs(got - ref));
        if (x <= 5.0f) worstRel = std::max(worstRel, std::fabs(got - ref) / ref);
        CHECK(got >= 0.0);
        CHECK(got <= 1.0);
    }
    CHECK(worstAbs < 1e-6);
    CHECK(worstRel < 2e-5);
    CHECK(earshot::math::expNeg(0.0f) == 1.0f);
    CHECK(earshot::math::expNeg(-1.0f) == 1.0f);
    CHECK(earshot::math::expNeg(std::nanf("")) == 1.0f);
    CHECK(earshot::math::expNeg(100.0f) == 0.0f);
}
