// SPDX-License-Identifier: MIT
#pragma once
// Double-precision RK4 integration of the augmented unicycle under a constant input, for tests.
#include <cmath>

namespace reference {

struct State {
    double x, y, v, th;
};

inline State derivative(const State& s, double a, double omega) {
    return {s.v * std::cos(s.th), s.v * std::sin(s.th), a, omega};
}

inline State rk4Step(const State& s, double a, double omega, double h) {
    auto add = [](const State& p, const State& d, double k) {
        return State{p.x + k * d.x, p.y + k * d.y, p.v + k * d.v, p.th + k * d.th};
    };
    const State k1 = derivative(s, a, omega);
    const State k2 = derivative(add(s, k1, h / 2), a, omega);
    const State k3 = derivative(add(s, k2, h / 2), a, omega);
    const State k4 = derivative(add(s, k3, h), a, omega);
    return {s.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x), s.y + h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
            s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v), s.th + h / 6 * (k1.th + 2 * k2.th + 2 * k3.th + k4.th)};
}

}  // namespace reference
