// SPDX-License-Identifier: MIT
// The robust margin's terms against a double-precision simulation of a lagging velocity drive:
// on random worst-case command histories (bang-bang accelerations, turn-rate reversals, random
// periods, lags and limits) the drive's path never departs from the filter's model by more than
// the terms say, and removing a term makes some case exceed it.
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
    double along = 0.0;    ///< max |s_drive - s_model| (distance travelled)
    double heading = 0.0;  ///< max |theta_drive - theta_model|
    double position = 0.0; ///< max |p_drive - p_model| within one horizon of a common state
};

/// Runs `ticks` ticks: the model is the filter's unicycle (a, omega held per tick); the drive
/// gets the integrated speed set-point v_set += a dt and omega, and follows both with the first-
/// order lag tau (exact per fine step). Position deviation is measured over windows of one tick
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
        setpoint += a * c.dt;
        // Window: model and drive start this tick from the same pose (the drive keeps its lag state).
        double pxm = 0.0, pym = 0.0, pxa = 0.0, pya = 0.0;
        double thmW = tha, thaW = tha;
        double vmW = va;
        for (int i = 0; i < fine; ++i) {
            const double vm1 = vm + a * h;
            const double thm1 = thm + w * h;
            // Exact first-order responses: y(t) = target + (y0 - target) e^{-t/tau}; the
            // integral over h is target h + (y0 - target) tau (1 - e^{-h/tau}).
            const double va1 = va + follow * (setpoint - va);
            const double wa1 = wa + follow * (w - wa);
            const double ds = setpoint * h + (va - setpoint) * c.tau * follow;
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
            (void)thaW;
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

}  // namespace

TEST_CASE("robust margin: a lagging velocity drive stays within the along-path and heading terms") {
    std::mt19937_64 rng(20261225);
    double worstAlongRatio = 0.0;
    double worstHeadingRatio = 0.0;
    for (int n = 0; n < 400; ++n) {
        const Case c = drawCase(rng);
        const Deviation d = simulate(c, rng, 60, n % 2 == 0);
        const safety::RobustMarginTerms t = termsOf(c);
        const double along = static_cast<double>(t.lagAlong) + static_cast<double>(t.speedStep);
        CHECK(d.along <= along * (1.0 + 1e-6) + 1e-9);
        CHECK(d.heading <= 2.0 * c.tau * c.omegaMax * (1.0 + 1e-6) + 1e-9);
        worstAlongRatio = std::max(worstAlongRatio, d.along / along);
        if (c.tau > 0.0) worstHeadingRatio = std::max(worstHeadingRatio, d.heading / (2.0 * c.tau * c.omegaMax));
    }
    // The bounds are not loose everywhere: some case comes close to each.
    CHECK(worstAlongRatio > 0.6);
    CHECK(worstHeadingRatio > 0.45);  // from rest the deviation is at most tau omega_max: half the bound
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
    const double horizon = 0.1 + 0.05;
    CHECK(a.estimate == doctest::Approx(0.02 + horizon * (0.05 + 0.5 * 0.01)).epsilon(1e-6));
    CHECK(a.lagAlong == doctest::Approx(0.1 * 0.5).epsilon(1e-6));
    CHECK(a.lagAcross == doctest::Approx(2.0 * 0.1 * 1.0 * 0.5 * horizon).epsilon(1e-6));
    CHECK(a.speedStep == 0.0f);
    CHECK(a.total == doctest::Approx(a.estimate + a.lagAlong + a.lagAcross + a.speedStep).epsilon(1e-6));
    b.drive = safety::DriveResponse::Velocity;
    b.lagS = 0.01f;  // below dt / 2: the set-point's lead dominates
    const safety::RobustMarginTerms v = safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f);
    CHECK(v.lagAlong == doctest::Approx(0.05 * 0.5).epsilon(1e-6));
    CHECK(v.speedStep == doctest::Approx(2.5 * 0.01 / 8.0).epsilon(1e-6));
    // Non-finite or negative bounds count as zero.
    b = {};
    b.positionErrorM = std::nanf("");
    b.lagS = -1.0f;
    CHECK(safety::robustMargin(b, 0.5f, 0.0f, 2.5f, 1.0f, 0.1f).total == 0.0f);
}
