// SPDX-License-Identifier: MIT
#pragma once
// Exact solution of the augmented unicycle  x' = v cos(theta), y' = v sin(theta), v' = a,
// theta' = omega  for a constant input (a, omega) over a time t, in double precision.
//   v(s) = v0 + a s,  theta(s) = theta0 + omega s
//   omega != 0: x(t) = x0 + [v sin(theta)/omega + a cos(theta)/omega^2]_0^t
//               y(t) = y0 + [-v cos(theta)/omega + a sin(theta)/omega^2]_0^t
//   |omega t| small: the same integrals with cos/sin expanded to third order in (omega s)
//               (truncation error below 1e-13 m for |omega t| < 1e-3, t <= 0.1 s, |v| <= 10 m/s).
#include <cmath>

namespace hal::host {

struct PlantState {
    double x = 0.0;
    double y = 0.0;
    double v = 0.0;
    double theta = 0.0;
};

/// State after time t [s] under constant (a [m/s^2], omega [rad/s]), given c0/s0 = cos/sin of
/// s.theta; stores cos/sin of the final heading in c1/s1 (so a caller chaining flows computes
/// each heading's trig once).
[[nodiscard]] inline PlantState unicycleFlow(const PlantState& s, double c0, double s0, double a, double omega,
                                             double t, double& c1, double& s1) {
    PlantState out;
    out.v = s.v + a * t;
    out.theta = s.theta + omega * t;
    if (std::fabs(omega * t) > 1e-3) {
        c1 = std::cos(out.theta);
        s1 = std::sin(out.theta);
        const double w2 = omega * omega;
        out.x = s.x + (out.v * s1 - s.v * s0) / omega + a * (c1 - c0) / w2;
        out.y = s.y + (-out.v * c1 + s.v * c0) / omega + a * (s1 - s0) / w2;
    } else {
        // cos(th0 + w s) = c0 (1 - w^2 s^2/2) - s0 (w s - w^3 s^3/6) + O((ws)^4), likewise sin.
        // I_k = integral_0^t (v0 + a s) s^k ds.
        const double t2 = t * t;
        const double t3 = t2 * t;
        const double t4 = t3 * t;
        const double t5 = t4 * t;
        const double i0 = s.v * t + a * t2 / 2.0;
        const double i1 = s.v * t2 / 2.0 + a * t3 / 3.0;
        const double i2 = s.v * t3 / 3.0 + a * t4 / 4.0;
        const double i3 = s.v * t4 / 4.0 + a * t5 / 5.0;
        const double w = omega;
        const double evenPart = i0 - w * w * i2 / 2.0;
        const double oddPart = w * i1 - w * w * w * i3 / 6.0;
        out.x = s.x + c0 * evenPart - s0 * oddPart;
        out.y = s.y + s0 * evenPart + c0 * oddPart;
        if (omega == 0.0) {
            c1 = c0;
            s1 = s0;
        } else {
            c1 = std::cos(out.theta);
            s1 = std::sin(out.theta);
        }
    }
    return out;
}

/// The same, computing the trig itself.
[[nodiscard]] inline PlantState unicycleFlow(const PlantState& s, double a, double omega, double t) {
    double c1 = 0.0;
    double s1 = 0.0;
    return unicycleFlow(s, std::cos(s.theta), std::sin(s.theta), a, omega, t, c1, s1);
}

/// Distance travelled, integral of |v0 + a s| over [0, t] (the speed may change sign).
[[nodiscard]] inline double travelledDistance(double v0, double a, double t) {
    const double v1 = v0 + a * t;
    if ((v0 >= 0.0) == (v1 >= 0.0) || a == 0.0) {
        return std::fabs(0.5 * (v0 + v1) * t);
    }
    const double tz = -v0 / a;  // zero crossing inside (0, t)
    return 0.5 * std::fabs(v0) * tz + 0.5 * std::fabs(v1) * (t - tz);
}

}  // namespace hal::host
