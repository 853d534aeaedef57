// SPDX-License-Identifier: MIT
// Differential-drive kinematics against the rigid-body velocity of the wheel contact points, and
// the drive model against the closed-form responses of a first-order lag, a ramp and a dead-band.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "hal_host/diff_drive.hpp"
#include "lcg.hpp"

namespace {

using hal::host::DiffDriveGeometry;
using hal::host::DriveImperfections;
using hal::host::DriveModel;
using hal::host::WheelSpeeds;

/// Spin rate of a wheel at lateral offset `side` (+b/2 left, -b/2 right) from the body twist, in
/// the world frame: the wheel centre's velocity v e + omega z x p, projected on the heading e and
/// divided by r (rolling without slip).
double wheelSpinReference(double v, double omega, double heading, double side, double r) {
    const double ex = std::cos(heading);
    const double ey = std::sin(heading);
    const double px = -side * ey;  // the wheel centre relative to the axle midpoint
    const double py = side * ex;
    const double vx = v * ex - omega * py;  // omega z x p = (-omega py, omega px)
    const double vy = v * ey + omega * px;
    return (vx * ex + vy * ey) / r;
}

}  // namespace

TEST_CASE("wheel speeds match the rigid-body velocity of the wheel centres, and invert") {
    support::Lcg rng{42};
    for (int i = 0; i < 500; ++i) {
        const DiffDriveGeometry g{0.1 + 0.9 * rng.uniform(), 0.02 + 0.2 * rng.uniform()};
        const double v = -2.0 + 4.0 * rng.uniform();
        const double omega = -3.0 + 6.0 * rng.uniform();
        const double heading = -M_PI + 2.0 * M_PI * rng.uniform();
        const WheelSpeeds w = hal::host::wheelSpeedsFor(v, omega, g);
        CAPTURE(i);
        CHECK(
            w.leftRadps ==
            doctest::Approx(wheelSpinReference(v, omega, heading, 0.5 * g.wheelBaseM, g.wheelRadiusM)).epsilon(1e-12));
        CHECK(
            w.rightRadps ==
            doctest::Approx(wheelSpinReference(v, omega, heading, -0.5 * g.wheelBaseM, g.wheelRadiusM)).epsilon(1e-12));
        double vBack = 0.0;
        double omegaBack = 0.0;
        hal::host::bodyVelocityFor(w, g, vBack, omegaBack);
        CHECK(std::fabs(vBack - v) < 1e-12);
        CHECK(std::fabs(omegaBack - omega) < 1e-12);
    }
}

TEST_CASE("spinning in place and driving straight are the two wheel-speed extremes") {
    const DiffDriveGeometry g{0.44, 0.08};
    const WheelSpeeds spin = hal::host::wheelSpeedsFor(0.0, 1.0, g);
    CHECK(spin.leftRadps == doctest::Approx(-0.22 / 0.08));
    CHECK(spin.rightRadps == doctest::Approx(0.22 / 0.08));
    const WheelSpeeds straight = hal::host::wheelSpeedsFor(0.8, 0.0, g);
    CHECK(straight.leftRadps == doctest::Approx(10.0));
    CHECK(straight.rightRadps == doctest::Approx(10.0));
}

TEST_CASE("an ideal drive passes the setpoint through in one step") {
    DriveModel drive;
    drive.setSetpoint(0.7, -0.3);
    drive.step(0.005);
    CHECK(drive.v() == 0.7);
    CHECK(drive.omega() == -0.3);
}

TEST_CASE("the lag is the first-order step response at every step instant") {
    for (const double h : {0.001, 0.002, 0.005}) {
        DriveImperfections imp;
        imp.lagS = 0.1;
        DriveModel drive(imp);
        drive.setSetpoint(0.8, -0.5);
        for (int n = 1; n <= 200; ++n) {
            drive.step(h);
            const double response = 1.0 - std::exp(-n * h / 0.1);  // y(t) = target (1 - e^(-t/lag))
            CAPTURE(h);
            CAPTURE(n);
            CHECK(std::fabs(drive.v() - 0.8 * response) < 1e-12);
            CHECK(std::fabs(drive.omega() + 0.5 * response) < 1e-12);
        }
    }
}

TEST_CASE("the rate limits make a step into a ramp of the limited slope") {
    DriveImperfections imp;
    imp.accelLimitMps2 = 2.0;
    imp.yawAccelLimitRadps2 = 5.0;
    DriveModel drive(imp);
    drive.setSetpoint(1.0, -1.0);
    const double h = 0.005;
    for (int n = 1; n <= 150; ++n) {
        drive.step(h);
        CAPTURE(n);
        CHECK(drive.v() == doctest::Approx(std::min(1.0, 2.0 * n * h)).epsilon(1e-12));
        CHECK(drive.omega() == doctest::Approx(-std::min(1.0, 5.0 * n * h)).epsilon(1e-12));
    }
    // Down again: the same slope.
    drive.setSetpoint(-1.0, 1.0);
    for (int n = 1; n <= 10; ++n) drive.step(h);
    CHECK(drive.v() == doctest::Approx(1.0 - 2.0 * 10 * h).epsilon(1e-12));
    CHECK(drive.omega() == doctest::Approx(-1.0 + 5.0 * 10 * h).epsilon(1e-12));
}

TEST_CASE("lag then rate limit: a ramp until the lag is slower than the limit, then the exponential") {
    // Continuous oracle for a step of 1 with lag T and limit A (A T < 1): y = A t until the lag's
    // rate (1 - y)/T falls to A, i.e. y = 1 - A T at t1 = (1 - A T)/A; then y = 1 - A T e^(-(t-t1)/T).
    const double lag = 0.1;
    const double limit = 2.0;
    DriveImperfections imp;
    imp.lagS = lag;
    imp.accelLimitMps2 = limit;
    DriveModel drive(imp);
    drive.setSetpoint(1.0, 0.0);
    const double h = 0.0005;
    const double t1 = (1.0 - limit * lag) / limit;
    double previous = 0.0;
    for (int n = 1; n <= 2000; ++n) {
        drive.step(h);
        const double t = n * h;
        const double oracle = t < t1 ? limit * t : 1.0 - limit * lag * std::exp(-(t - t1) / lag);
        CAPTURE(t);
        CHECK(std::fabs(drive.v() - oracle) < 2e-3);
        CHECK(drive.v() - previous <= limit * h + 1e-15);
        previous = drive.v();
    }
}

TEST_CASE("the dead-band zeroes small setpoints only, either sign") {
    DriveImperfections imp;
    imp.deadbandMps = 0.05;
    imp.deadbandRadps = 0.1;
    DriveModel drive(imp);
    drive.setSetpoint(0.049, -0.099);
    drive.step(0.005);
    CHECK(drive.v() == 0.0);
    CHECK(drive.omega() == 0.0);
    drive.setSetpoint(-0.049, 0.099);
    drive.step(0.005);
    CHECK(drive.v() == 0.0);
    CHECK(drive.omega() == 0.0);
    drive.setSetpoint(0.05, -0.1);
    drive.step(0.005);
    CHECK(drive.v() == 0.05);
    CHECK(drive.omega() == -0.1);
    drive.setSetpoint(-0.3, 0.4);
    drive.step(0.005);
    CHECK(drive.v() == -0.3);
    CHECK(drive.omega() == 0.4);
}

TEST_CASE("reset sets output and setpoint: a drive already at speed stays there") {
    DriveImperfections imp;
    imp.lagS = 0.2;
    imp.accelLimitMps2 = 1.0;
    DriveModel drive(imp);
    drive.reset(0.6, 0.2);
    for (int n = 0; n < 100; ++n) drive.step(0.005);
    CHECK(drive.v() == doctest::Approx(0.6).epsilon(1e-12));
    CHECK(drive.omega() == doctest::Approx(0.2).epsilon(1e-12));
}
