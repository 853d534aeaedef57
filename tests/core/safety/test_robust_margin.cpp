// SPDX-License-Identifier: MIT
// The robust margin's terms against a double-precision simulation of a lagging velocity drive
// given the led set-point (app::StateEstimator::speedCommand): on random worst-case command
// histories (bang-bang accelerations, turn-rate reversals, random periods, lags and limits) the
// drive's path never departs from the filter's model by more than the terms say; without the
// lag term, or without the lead, some braking case overruns.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earshot/safety/robust_margin.hpp"

namespace safety = earshot::safety;

namespace {

struct Case {
    double dt, tau, aMax, omegaMax, vMax;
};

struct Deviation {
    double along = 0.0;     ///< max |s_drive - s_model| (distance travelled)
    double heading = 0.0;   ///< max |theta_drive - theta_model|
    double position = 0.0;  ///< max |p_drive - p_model| within one horizon of a common state
};

/// The led speed command: a first-order lag tau that starts the tick at `from` ends it at `to`.
double ledCommand(double from, double to, double dt, double tau) {
    return tau > 0.0 ? from + (to - from) / (1.0 - std::exp(-dt / tau)) : to;
}

/// Runs `ticks` ticks: the model is the filter's unicycle (a, omega held per tick); the drive
/// gets the led command of the integrated speed set-point v_set += a dt, and omega, and follows
/// both with the first-order lag tau (exact per fine step). Position deviation is measured over windows of one tick
/// started from a common state.
Deviation simulate(const Case& c, std::mt19937_64& rng, int ticks, bool bangBang) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const int fine = 200;
    const double h = c.dt / fine;
    const double follow = c.tau > 0.0 ? 1.0 - std::exp(-h / c.tau) : 1.0;
    double vm = u01(rng) * c.vMax;  // model speed
    double va = vm;                 // drive speed
    double wa = 0.0;                // drive yaw rate
    double sm = 0.0, sa = 0.0, thm = 0.0, tha = 0.0;
    double setpoint = vm;
    Deviation d;
    double a = 0.0, w = 0.0;
    for (int k = 0; k < ticks; ++k) {
        if (bangBang) {
            if (u01(rng) < 0.3) a = u01(rng) < 0.5 ? -c.aMax : c.aMax;
            if (u01(rng) < 0.3) w = u01(rng) < 0.5 ? -c.omegaMax : c.omegaMax;
        } else {
            a = (2.0 * u01(rng) - 1.0) * c.aMax;
            w = (2.0 * u01(rng) - 1.0) * c.omegaMax;
        }
        // The model's speed stays in [0, vMax] (the filter's nominal never exceeds it).
        a = std::clamp(a, -vm / c.dt, (c.vMax - vm) / c.dt);
        const double command = std::max(0.0, ledCommand(setpoint, setpoint + a * c.dt, c.dt, c.tau));
        setpoint += a * c.dt;
        // Window: model and drive start this tick from the same pose (the drive keeps its lag state).
        double pxm = 0.0, pym = 0.0, pxa = 0.0, pya = 0.0;
        double thmW = tha;
        double vmW = va;
        for (int i = 0; i < fine; ++i) {
            const double vm1 = vm + a * h;
            const double thm1 = thm + w * h;
            // Exact first-order responses: y(t) = target + (y0 - target) e^{-t/tau}; the
            // integral over h is target h + (y0 - target) tau (1 - e^{-h/tau}).
            const double va1 = va + follow * (command - va);
            const double wa1 = wa + follow * (w - wa);
            const double ds = command * h + (va - command) * c.tau * follow;
            const double tha1 = tha + w * h + (wa - w) * c.tau * follow;
            sm += 0.5 * (vm + vm1) * h;
            sa += ds;
            // One-tick window from the common state (model from the drive's pose and speed).
            const double vmW1 = vmW + a * h;
            const double thmW1 = thmW + w * h;
            pxm += 0.5 * (vmW + vmW1) * std::cos(0.5 * (thmW + thmW1)) * h;
            pym += 0.5 * (vmW + vmW1) * std::sin(0.5 * (thmW + thmW1)) * h;
            pxa += ds * std::cos(0.5 * (tha + tha1));
            pya += ds * std::sin(0.5 * (tha + tha1));
            vm = vm1;
            thm = thm1;
            va = va1;
            wa = wa1;
            tha = tha1;
            vmW = vmW1;
            thmW = thmW1;
            d.along = std::max(d.along, std::fabs(sa - sm));
            d.heading = std::max(d.heading, std::fabs(tha - thm));
            d.position = std::max(d.position, std::hypot(pxa - pxm, pya - pym));
        }
    }
    return d;
}

safety::RobustMarginTerms termsOf(const Case& c) {
    safety::UncertaintyBounds b;
    b.lagS = static_cast<float>(c.tau);
    b.drive = safety::DriveResponse::Velocity;
    return safety::robustMargin(b, static_cast<float>(c.vMax), 0.0f, static_cast<float>(c.aMax),
                                static_cast<float>(c.omegaMax), static_cast<float>(c.dt));
}

Case drawCase(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    Case c;
    c.dt = 0.02 + 0.18 * u01(rng);
    c.tau = u01(rng) < 0.1 ? 0.0 : 0.15 * u01(rng);
    c.aMax = 1.0 + 3.0 * u01(rng);
    c.omegaMax = 0.5 + 1.5 * u01(rng);
    c.vMax = 0.3 + 0.9 * u01(rng);
    return c;
}

/// How the drive is told to brake: the led set-point (held at or above zero, as the loop sends
/// it), the plain set-point, or a braking tick's step to zero.
enum class Braking { Led, Plain, StepToZero };

/// What braking at a_max from the set-point v0 to a stop covers: the filter's model (a held per
/// tick, the last tick's a just enough to stop) in `model`, a lagging drive that starts off the
/// set-point by e0 as the return value.
double brakingDistance(const Case& c, double v0, double e0, Braking how, double& model) {
    const int fine = 400;
    const double h = c.dt / fine;
    const double follow = c.tau > 0.0 ? 1.0 - std::exp(-h / c.tau) : 1.0;
    double va = v0 + e0, sa = 0.0, setpoint = v0;
    model = 0.0;
    for (int k = 0; k < 100000 && (setpoint > 0.0 || std::fabs(va) > 1e-9); ++k) {
        const double next = std::max(0.0, setpoint - c.aMax * c.dt);
        model += 0.5 * (setpoint + next) * c.dt;
        double command = next;
        if (how == Braking::Led) command = std::max(0.0, ledCommand(setpoint, next, c.dt, c.tau));
        if (how == Braking::StepToZero) command = 0.0;
        setpoint = next;
        for (int i = 0; i < fine; ++i) {
            const double va1 = va + follow * (command - va);
            sa += command * h + (va - command) * c.tau * follow;
            va = va1;
        }
    }
    return sa;
}

}  // namespace

TEST_CASE("robust margin: braking with a lagging velocity drive stops within the along-path terms") {
    // The filter plans to brake at a_max from v0 (its model stops after about v0^2 / (2 a_max));
    // the drive starts off the set-point by up to the estimate's speed error plus the set-point's
    // window (the worst its error can be, safety::setpointWindow) and follows the led commands,
    // or a braking tick's step to zero.
    std::mt19937_64 rng(20261225);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    double worstRatio = 0.0;
    double worstWithoutLag = 0.0;
    double worstWithoutStop = 0.0;
    double worstWithoutLead = 0.0;
    for (int n = 0; n < 2000; ++n) {
        const Case c = drawCase(rng);
        safety::UncertaintyBounds b;
        b.lagS = static_cast<float>(c.tau);
        b.speedErrorMps = static_cast<float>(0.1 * u01(rng));
        b.drive = safety::DriveResponse::Velocity;
        const safety::RobustMarginTerms t =
            safety::robustMargin(b, static_cast<float>(c.vMax), 0.0f, static_cast<float>(c.aMax),
                                 static_cast<float>(c.omegaMax), static_cast<float>(c.dt));
        const double worstError = static_cast<double>(b.speedErrorMps + safety::setpointWindow(b));
        const double v0 = c.vMax * (0.2 + 0.8 * u01(rng));
        const double e0 = (u01(rng) < 0.5 ? 1.0 : 2.0 * u01(rng) - 1.0) * worstError;
        const double bound = static_cast<double>(t.lagAlong + t.speedStep);
        double modelStop = 0.0;
        const double overrun = brakingDistance(c, v0, e0, Braking::Led, modelStop) - modelStop;
        CHECK(overrun <= bound * (1.0 + 1e-5) + 1e-9);
        const double stepped = brakingDistance(c, v0, 0.0, Braking::StepToZero, modelStop) - modelStop;
        CHECK(stepped <= bound * (1.0 + 1e-5) + 1e-9);
        if (bound > 0.0) worstRatio = std::max({worstRatio, overrun / bound, stepped / bound});
        if (t.speedStep > 0.0f) worstWithoutLag = std::max(worstWithoutLag, overrun / static_cast<double>(t.speedStep));
        // The stop term: a drive never told to reverse cannot brake faster than v / tau.
        const double withoutStop = bound - 0.5 * c.aMax * c.tau * c.tau;
        if (withoutStop > 0.0) {
            const double noError = brakingDistance(c, v0, 0.0, Braking::Led, modelStop) - modelStop;
            worstWithoutStop = std::max(worstWithoutStop, noError / withoutStop);
        }
        // The same drive given the plain set-point trails it and brakes tau late.
        if (bound > 0.0) {
            const double plain = brakingDistance(c, v0, 0.0, Braking::Plain, modelStop) - modelStop;
            worstWithoutLead = std::max(worstWithoutLead, plain / bound);
        }
    }
    CHECK(worstRatio > 0.6);        // the bound is close on some case
    CHECK(worstWithoutLag > 1.0);   // without the lag term it fails
    CHECK(worstWithoutStop > 1.0);  // ... and without its stop part
    CHECK(worstWithoutLead > 1.0);  // the term holds for the led commands only
    MESSAGE("worst overrun / bound " << worstRatio << ", without the stop part " << worstWithoutStop
                                     << ", plain set-point " << worstWithoutLead);
}

TEST_CASE("robust margin: within one horizon the heading trails by at most 2 omega_max min(s, tau)") {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    double worst = 0.0;
    for (int n = 0; n < 2000; ++n) {
        const Case c = drawCase(rng);
        const double w0 = (2.0 * u01(rng) - 1.0) * c.omegaMax;       // the drive's yaw rate now
        const double w = u01(rng) < 0.5 ? -c.omegaMax : c.omegaMax;  // the new command
        const int fine = 400;
        const double h = c.dt / fine;
        const double follow = c.tau > 0.0 ? 1.0 - std::exp(-h / c.tau) : 1.0;
        double wa = w0, dev = 0.0;
        for (int i = 1; i <= fine; ++i) {
            dev += (w - wa) * c.tau * follow;  // exact integral of w - wa over the step
            wa += follow * (w - wa);
            const double s = i * h;
            const double bound = 2.0 * c.omegaMax * std::min(s, c.tau);
            CHECK(std::fabs(dev) <= bound * (1.0 + 1e-6) + 1e-12);
            if (bound > 0.0) worst = std::max(worst, std::fabs(dev) / bound);
        }
    }
    CHECK(worst > 0.6);
}

TEST_CASE("robust margin: within one horizon the drive's position stays inside the margin") {
    std::mt19937_64 rng(7);
    double worstRatio = 0.0;
    for (int n = 0; n < 400; ++n) {
        const Case c = drawCase(rng);
        const Deviation d = simulate(c, rng, 40, n % 2 == 1);
        const double total = static_cast<double>(termsOf(c).total);
        CHECK(d.position <= total * (1.0 + 1e-6) + 1e-9);
        worstRatio = std::max(worstRatio, d.position / total);
    }
    CHECK(worstRatio > 0.05);
}

TEST_CASE("robust margin: terms from the bounds") {
    safety::UncertaintyBounds b;
    CHECK(safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f).total == 0.0f);
    b.positionErrorM = 0.02f;
    b.headingErrorRad = 0.01f;
    b.speedErrorMps = 0.05f;
    b.latencyS = 0.05f;
    b.lagS = 0.1f;
    const safety::RobustMarginTerms a = safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f);
    const double horizon = 0.1 + 0.05;  // dt + latency, longer than the lag 0.1
    CHECK(a.estimate == doctest::Approx(0.02 + horizon * (0.05 + 0.5 * 0.01)).epsilon(1e-6));
    CHECK(a.lagAlong == doctest::Approx(0.1 * 0.5).epsilon(1e-6));
    CHECK(a.lagAcross == doctest::Approx(2.0 * 1.0 * 0.5 * (0.1 * horizon - 0.5 * 0.1 * 0.1)).epsilon(1e-6));
    CHECK(a.speedStep == 0.0f);
    CHECK(a.total == doctest::Approx(a.estimate + a.lagAlong + a.lagAcross + a.speedStep).epsilon(1e-6));
    b.drive = safety::DriveResponse::Velocity;
    b.lagS = 0.2f;  // longer than the horizon
    const safety::RobustMarginTerms v = safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f);
    // Led set-point: tau times the speed error plus the window (the speed error), and the stop
    // a lag never told to reverse makes, a_max tau^2 / 2.
    CHECK(safety::setpointWindow(b) == doctest::Approx(0.05).epsilon(1e-6));
    CHECK(v.lagAlong == doctest::Approx(0.2 * (0.05 + 0.05) + 0.5 * 2.5 * 0.2 * 0.2).epsilon(1e-6));
    CHECK(v.lagAcross == doctest::Approx(2.0 * 1.0 * 0.5 * 0.5 * horizon * horizon).epsilon(1e-6));
    // The led drive's lead on the ramp: a dt (kappa - tau - dt/2), kappa = dt / (1 - e^(-dt/tau)).
    const double kappa = 0.1 / (1.0 - std::exp(-0.1 / 0.2));
    CHECK(v.speedStep == doctest::Approx(2.5 * 0.1 * (kappa - 0.2 - 0.05)).epsilon(1e-4));
    b.lagS = 0.0f;  // no lag: the step, a dt^2 / 2
    CHECK(safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f).speedStep ==
          doctest::Approx(2.5 * 0.01 / 2.0).epsilon(1e-6));
    b.lagS = 0.2f;
    // Dead-bands: a speed error d_v and a yaw-rate error d_omega over the horizon.
    b.deadbandMps = 0.02f;
    b.deadbandRadps = 0.05f;
    const safety::RobustMarginTerms d = safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f);
    CHECK(d.estimate - v.estimate ==
          doctest::Approx(horizon * 0.02 + 0.5 * 0.5 * 0.05 * horizon * horizon).epsilon(1e-4));
    // Non-finite or negative bounds count as zero.
    b = {};
    b.positionErrorM = std::nanf("");
    b.lagS = -1.0f;
    CHECK(safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f).total == 0.0f);
}
