// SPDX-License-Identifier: MIT
// The plant's closed-form flow against an independent oracle: RK4 on the ODE at 1 us in double.
#include <doctest/doctest.h>

#include <cmath>

#include "hal_host/clocks.hpp"
#include "hal_host/simulated_plant.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace {

using hal::host::PlantState;

PlantState rk4(PlantState s, double a, double w, double t, int steps) {
    const double h = t / steps;
    auto f = [&](const PlantState& q) { return PlantState{q.v * std::cos(q.theta), q.v * std::sin(q.theta), a, w}; };
    auto add = [](const PlantState& p, const PlantState& d, double k) {
        return PlantState{p.x + k * d.x, p.y + k * d.y, p.v + k * d.v, p.theta + k * d.theta};
    };
    for (int i = 0; i < steps; ++i) {
        const PlantState k1 = f(s);
        const PlantState k2 = f(add(s, k1, h / 2));
        const PlantState k3 = f(add(s, k2, h / 2));
        const PlantState k4 = f(add(s, k3, h));
        s.x += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
        s.y += h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
        s.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
        s.theta += h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta);
    }
    return s;
}

}  // namespace

TEST_CASE("closed-form unicycle flow matches RK4 for every kind of constant command") {
    const double as[] = {0.0, 2.5, -2.5, 0.37};
    const double ws[] = {0.0, 1.0, -1.0, 1e-5, -3e-4, 2e-3, 0.5};
    const double vs[] = {0.0, 0.5, -0.3, 1.2};
    for (const double a : as) {
        for (const double w : ws) {
            for (const double v : vs) {
                const PlantState s0{1.5, -2.0, v, 0.7};
                const PlantState exact = hal::host::unicycleFlow(s0, a, w, 0.1);
                const PlantState ref = rk4(s0, a, w, 0.1, 1000);
                CAPTURE(a);
                CAPTURE(w);
                CAPTURE(v);
                CHECK(std::fabs(exact.x - ref.x) < 1e-12);
                CHECK(std::fabs(exact.y - ref.y) < 1e-12);
                CHECK(std::fabs(exact.v - ref.v) < 1e-12);
                CHECK(std::fabs(exact.theta - ref.theta) < 1e-12);
            }
        }
    }
}

TEST_CASE("travelled distance integrates |v| through a sign change") {
    // v0 = 0.2, a = -2.5 over 0.1 s: v crosses zero at 0.08 s, ends at -0.05.
    const double d = hal::host::travelledDistance(0.2, -2.5, 0.1);
    double ref = 0.0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        const double t = (i + 0.5) * 0.1 / n;
        ref += std::fabs(0.2 - 2.5 * t) * 0.1 / n;
    }
    CHECK(d == doctest::Approx(ref).epsilon(1e-9));
    CHECK(hal::host::travelledDistance(0.5, 0.0, 0.1) == doctest::Approx(0.05));
}

TEST_CASE("plant holds the command between writes and rejects non-finite commands") {
    hal::host::SimClock clock;
    hal::host::SimulatedPlant plant(PlantState{0, 0, 0, 0}, clock, 10);
    hal::ActuatorCommand cmd;
    cmd.accelMps2 = 1.0f;
    CHECK(plant.write(cmd) == hal::Status::Ok);
    int calls = 0;
    plant.advance(0.1, [&](double, const PlantState&, double) { ++calls; });
    plant.advance(0.1, [&](double, const PlantState&, double) { ++calls; });
    CHECK(calls == 20);
    CHECK(plant.state().v == doctest::Approx(0.2));
    CHECK(plant.state().x == doctest::Approx(0.5 * 1.0 * 0.2 * 0.2));
    CHECK(plant.pathLengthM() == doctest::Approx(0.02));
    cmd.accelMps2 = NAN;
    CHECK(plant.write(cmd) == hal::Status::Invalid);
    CHECK(plant.faults().rejectedCommands == 1);
    CHECK(plant.heldAccel() == 0.0);
}
