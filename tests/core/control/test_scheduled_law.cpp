// SPDX-License-Identifier: MIT
// The scheduled nominal law reaches a waypoint at any bearing from 1,000 random start states
// without obstacles: a double-precision unicycle (RK4 substeps under the zero-order hold) driven
// by scheduledCommand alone, gains drawn over the documented ranges. It arrives within a time
// bound, never circles, and at a final goal arrives slowly and comes to rest near it. The
// paper's law is unchanged (nominalFor with NominalLaw::Paper is nominalCommand, and both are the
// paper's formula worked out in double).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "earshot/control/nominal.hpp"
#include "lcg.hpp"
#include "unicycle_reference.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace control = earshot::control;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kReach = 0.25;

struct Draw {
    control::NominalGains gains;
    double dt;
    reference::State start;
    double tx, ty, distance;
};

Draw draw(support::Lcg& rng) {
    auto u = [&](double a, double b) { return a + (b - a) * rng.uniform(); };
    Draw d;
    d.gains.k1 = static_cast<float>(u(0.5, 2.0));
    d.gains.k2 = static_cast<float>(u(0.5, 2.0));
    d.gains.vDesMps = static_cast<float>(u(0.3, 1.2));
    d.gains.aMax = static_cast<float>(u(1.0, 4.0));
    d.gains.omegaMax = static_cast<float>(u(0.5, 2.0));
    d.gains.law = control::NominalLaw::Scheduled;
    d.dt = u(0.02, 0.2);
    d.start = {u(-2.0, 2.0), u(-2.0, 2.0), u(0.0, 1.5) * d.gains.vDesMps, u(-kPi, kPi)};
    const double bearing = u(-kPi, kPi);
    d.distance = u(0.3, 8.0);
    d.tx = d.start.x + d.distance * std::cos(bearing);
    d.ty = d.start.y + d.distance * std::sin(bearing);
    return d;
}

UnicycleState toFloat(const reference::State& s) {
    return UnicycleState{static_cast<float>(s.x), static_cast<float>(s.y), static_cast<float>(s.v),
                         static_cast<float>(s.th)};
}

/// One control period: the command held over dt, integrated in 8 RK4 substeps.
reference::State advance(const reference::State& s, const Vec2f& u, double dt) {
    reference::State next = s;
    for (int i = 0; i < 8; ++i) next = reference::rk4Step(next, u.x(), u.y(), dt / 8);
    return next;
}

/// The time bound: brake from the start speed (at most 1.5 v_des / a_max, drifting at most
/// v0^2 / (2 a_max) away), turn toward the target in place (at most pi / omega_max, and the
/// heading gain's settling 3 / k2), ramp up to speed (3 / k1), then drive the distance plus the
/// drift at no less than half of v_des (the turn bound only slows the robot near the target),
/// plus a few control periods of latency and 2 s of slack.
double timeBound(const Draw& d) {
    const double v0 = d.start.v;
    const double aMax = d.gains.aMax, vDes = d.gains.vDesMps;
    const double drift = v0 * v0 / (2.0 * aMax);
    return v0 / aMax + kPi / d.gains.omegaMax + 3.0 / d.gains.k2 + 3.0 / d.gains.k1 +
           (d.distance + 2.0 * drift) / (0.5 * vDes) + 5.0 * d.dt + 2.0;
}

}  // namespace

TEST_CASE("scheduled law: reaches a waypoint at any bearing from 1,000 random start states, never circling") {
    support::Lcg rng{1000};
    double worstTimeRatio = 0.0;
    double worstTurns = 0.0;
    int failures = 0;
    for (int trial = 0; trial < 1000; ++trial) {
        const Draw d = draw(rng);
        const control::TargetKind kind{false, static_cast<float>(d.dt)};
        const Vec2f target(static_cast<float>(d.tx), static_cast<float>(d.ty));
        const double bound = timeBound(d);
        reference::State s = d.start;
        double t = 0.0;
        double maxTurn = 0.0;
        bool reached = false;
        while (t < bound + 30.0) {
            if (std::hypot(s.x - d.tx, s.y - d.ty) <= kReach) {
                reached = true;
                break;
            }
            const Vec2f u = control::scheduledCommand(toFloat(s), target, d.gains, kind);
            REQUIRE(std::fabs(u.x()) <= d.gains.aMax * (1.0f + 1e-6f));
            REQUIRE(std::fabs(u.y()) <= d.gains.omegaMax * (1.0f + 1e-6f));
            s = advance(s, u, d.dt);
            t += d.dt;
            maxTurn = std::max(maxTurn, std::fabs(s.th - d.start.th) / (2.0 * kPi));
        }
        CAPTURE(trial);
        CAPTURE(d.gains.k1);
        CAPTURE(d.gains.k2);
        CAPTURE(d.gains.vDesMps);
        CAPTURE(d.gains.aMax);
        CAPTURE(d.gains.omegaMax);
        CAPTURE(d.dt);
        CAPTURE(d.distance);
        CAPTURE(t);
        CAPTURE(bound);
        CHECK(reached);
        CHECK(t <= bound);
        CHECK(maxTurn < 1.0);  // not one full turn of the heading, let alone circling
        failures += reached && t <= bound ? 0 : 1;
        worstTimeRatio = std::max(worstTimeRatio, t / bound);
        worstTurns = std::max(worstTurns, maxTurn);
    }
    MESSAGE("scheduled law: " << failures << " of 1000 missed; time / bound <= " << worstTimeRatio
                              << ", heading turned <= " << worstTurns << " turns");
}

TEST_CASE("scheduled law: at a final goal it arrives slowly and comes to rest near it") {
    support::Lcg rng{2000};
    double worstArrival = 0.0;
    double worstOvershoot = 0.0;
    double worstFinalSpeed = 0.0;
    double worstFinalDistance = 0.0;
    for (int trial = 0; trial < 1000; ++trial) {
        const Draw d = draw(rng);
        const control::TargetKind kind{true, static_cast<float>(d.dt)};
        const Vec2f target(static_cast<float>(d.tx), static_cast<float>(d.ty));
        const double bound = timeBound(d);
        const double aMax = d.gains.aMax;
        reference::State s = d.start;
        double t = 0.0;
        double arrivalSpeed = -1.0;
        double arrivedAt = 0.0;
        double farAfter = 0.0;
        while (t < bound + 10.0) {
            const double dist = std::hypot(s.x - d.tx, s.y - d.ty);
            if (arrivalSpeed < 0.0 && dist <= kReach) {
                arrivalSpeed = std::fabs(s.v);
                arrivedAt = t;
            }
            if (arrivalSpeed >= 0.0) {
                farAfter = std::max(farAfter, dist);
                if (t > arrivedAt + 10.0) break;
            }
            const Vec2f u = control::scheduledCommand(toFloat(s), target, d.gains, kind);
            s = advance(s, u, d.dt);
            t += d.dt;
        }
        CAPTURE(trial);
        CAPTURE(d.gains.vDesMps);
        CAPTURE(aMax);
        CAPTURE(d.dt);
        REQUIRE(arrivalSpeed >= 0.0);
        CHECK(arrivedAt <= bound);
        // Speed bound sqrt(a_max d) at the last tick's distance, at most kReach + v dt away.
        const double vLimit = std::sqrt(aMax * (kReach + d.gains.vDesMps * d.dt)) + 1e-3;
        CHECK(arrivalSpeed <= vLimit);
        worstArrival = std::max(worstArrival, arrivalSpeed / std::sqrt(aMax * kReach));
        // Braking at up to a_max from the arrival speed, plus a tick of travel: it stays close,
        // and ends at rest.
        const double overshoot = farAfter - kReach;
        const double allowed = arrivalSpeed * arrivalSpeed / (2.0 * 0.5 * aMax) + arrivalSpeed * d.dt + 0.01;
        CHECK(overshoot <= allowed);
        worstOvershoot = std::max(worstOvershoot, overshoot);
        // At rest, or creeping at the stop law's sqrt(a_max d) within centimetres of the goal
        // (a large dt dithers there; the tracker has long declared it reached).
        const double finalDistance = std::hypot(s.x - d.tx, s.y - d.ty);
        CHECK(finalDistance <= 0.05);
        CHECK(std::fabs(s.v) <= 0.05);
        worstFinalSpeed = std::max(worstFinalSpeed, std::fabs(s.v));
        worstFinalDistance = std::max(worstFinalDistance, finalDistance);
    }
    MESSAGE("stop: arrival speed / sqrt(a_max 0.25) <= "
            << worstArrival << ", overshoot past the tolerance <= " << worstOvershoot << " m; 10 s later at most "
            << worstFinalDistance << " m away at " << worstFinalSpeed << " m/s");
}

TEST_CASE("paper law unchanged: nominalFor(Paper) is nominalCommand, the paper's formula in double") {
    support::Lcg rng{3};
    for (int k = 0; k < 20000; ++k) {
        control::NominalGains g;
        g.k1 = static_cast<float>(0.5 + 1.5 * rng.uniform());
        g.k2 = static_cast<float>(0.5 + 1.5 * rng.uniform());
        g.vDesMps = static_cast<float>(0.3 + 0.9 * rng.uniform());
        g.aMax = static_cast<float>(1.0 + 3.0 * rng.uniform());
        g.omegaMax = static_cast<float>(0.5 + 1.5 * rng.uniform());
        g.law = control::NominalLaw::Paper;
        const UnicycleState s{static_cast<float>(10 * rng.uniform() - 5), static_cast<float>(10 * rng.uniform() - 5),
                              static_cast<float>(2 * rng.uniform() - 0.5), static_cast<float>(8 * rng.uniform() - 4)};
        const Vec2f target(static_cast<float>(10 * rng.uniform() - 5), static_cast<float>(10 * rng.uniform() - 5));
        const control::TargetKind kind{rng.below(2) == 0, 0.1f};
        const Vec2f paper = control::nominalCommand(s, target, g);
        const Vec2f viaFor = control::nominalFor(s, target, g, kind);
        CHECK(viaFor == paper);  // bit for bit
        const double a = std::clamp(-static_cast<double>(g.k1) * (s.v - g.vDesMps), -static_cast<double>(g.aMax),
                                    static_cast<double>(g.aMax));
        double e = s.theta - std::atan2(target.y() - s.y, target.x() - static_cast<double>(s.x));
        e = std::remainder(e, 2.0 * kPi);
        if (std::fabs(std::fabs(e) - kPi) < 1e-4) continue;  // at +-pi either sign is the paper's
        const double omega = std::clamp(-static_cast<double>(g.k2) * e, -static_cast<double>(g.omegaMax),
                                        static_cast<double>(g.omegaMax));
        CHECK(paper.x() == doctest::Approx(a).epsilon(1e-5).scale(1.0));
        CHECK(paper.y() == doctest::Approx(omega).epsilon(1e-5).scale(1.0));
    }
    // The scheduled law is a different law: it differs from the paper's somewhere.
    control::NominalGains g;
    g.law = control::NominalLaw::Scheduled;
    const UnicycleState s{0.0f, 0.0f, 0.5f, 0.0f};
    const Vec2f behind(-1.0f, 0.1f);
    CHECK(control::nominalFor(s, behind, g, control::TargetKind{false, 0.1f}) != control::nominalCommand(s, behind, g));
}
