// SPDX-License-Identifier: MIT
#pragma once
// Independent test oracle for the 2-variable QP, in double precision, by brute-force
// enumeration: the unconstrained point, the projection onto every line (rows and box edges) and
// every pairwise intersection; the feasible candidate of least cost is the optimum. O(m^3).
// Shares no code with the solver under test.
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace oracle {

struct Line {  // nx * u + ny * w >= b, normalised so that |n| = 1
    double nx, ny, b;
};

struct Qp {
    double tx = 0, ty = 0;  // target
    double wx = 1, wy = 1;  // weights
    double lox = -1, hix = 1, loy = -1, hiy = 1;
    std::vector<Line> rows;  // normalised; zero rows are handled by the caller
};

struct Solution {
    bool feasible = false;
    double x = 0, y = 0;
    double cost = 0;
};

inline double costOf(const Qp& q, double x, double y) {
    return q.wx * (x - q.tx) * (x - q.tx) + q.wy * (y - q.ty) * (y - q.ty);
}

inline bool isFeasible(const Qp& q, double x, double y, double tol) {
    if (x < q.lox - tol || x > q.hix + tol || y < q.loy - tol || y > q.hiy + tol) return false;
    for (const Line& l : q.rows) {
        if (l.nx * x + l.ny * y < l.b - tol) return false;
    }
    return true;
}

/// Exact optimum by enumeration. Works in the weighted space internally (z = sqrt(W) u).
inline Solution solve(const Qp& q, double tol = 1e-9) {
    const double sx = std::sqrt(q.wx), sy = std::sqrt(q.wy);
    // All lines in z-space, normalised: rows then the four box edges.
    std::vector<Line> lines;
    lines.reserve(q.rows.size() + 4);
    for (const Line& l : q.rows) {
        const double nx = l.nx / sx, ny = l.ny / sy;
        const double n = std::hypot(nx, ny);
        lines.push_back({nx / n, ny / n, l.b / n});
    }
    lines.push_back({1, 0, q.lox * sx});
    lines.push_back({-1, 0, -q.hix * sx});
    lines.push_back({0, 1, q.loy * sy});
    lines.push_back({0, -1, -q.hiy * sy});
    const double tzx = q.tx * sx, tzy = q.ty * sy;

    Solution best;
    best.cost = std::numeric_limits<double>::infinity();
    auto consider = [&](double zx, double zy) {
        const double x = zx / sx, y = zy / sy;
        if (!isFeasible(q, x, y, tol)) return;
        const double c = costOf(q, x, y);
        if (c < best.cost) {
            best = {true, x, y, c};
        }
    };
    consider(tzx, tzy);
    for (const Line& l : lines) {
        const double s = l.nx * tzx + l.ny * tzy - l.b;
        consider(tzx - s * l.nx, tzy - s * l.ny);
    }
    for (std::size_t i = 0; i < lines.size(); ++i) {
        for (std::size_t j = i + 1; j < lines.size(); ++j) {
            const Line& a = lines[i];
            const Line& b = lines[j];
            const double det = a.nx * b.ny - a.ny * b.nx;
            if (std::fabs(det) < 1e-14) continue;
            consider((a.b * b.ny - a.ny * b.b) / det, (a.nx * b.b - a.b * b.nx) / det);
        }
    }
    return best;
}

/// KKT check of a candidate optimum u: primal feasibility within tol, and multipliers
/// lambda >= 0 on the active constraints with 2 W (u - target) = sum lambda_i n_i.
/// Returns the stationarity residual (infinity when no nonnegative multipliers fit).
inline double kktResidual(const Qp& q, double x, double y, double activeTol) {
    struct Active {
        double nx, ny;
    };
    std::vector<Active> act;
    for (const Line& l : q.rows) {
        if (std::fabs(l.nx * x + l.ny * y - l.b) <= activeTol) act.push_back({l.nx, l.ny});
    }
    if (std::fabs(x - q.lox) <= activeTol) act.push_back({1, 0});
    if (std::fabs(x - q.hix) <= activeTol) act.push_back({-1, 0});
    if (std::fabs(y - q.loy) <= activeTol) act.push_back({0, 1});
    if (std::fabs(y - q.hiy) <= activeTol) act.push_back({0, -1});
    const double gx = 2 * q.wx * (x - q.tx), gy = 2 * q.wy * (y - q.ty);
    double best = std::hypot(gx, gy);  // no active constraint: gradient must vanish
    for (std::size_t i = 0; i < act.size(); ++i) {
        // one multiplier: lambda = g . n / |n|^2 >= 0
        const double lam = gx * act[i].nx + gy * act[i].ny;
        if (lam >= -1e-9) {
            best = std::min(best, std::hypot(gx - lam * act[i].nx, gy - lam * act[i].ny));
        }
        for (std::size_t j = i + 1; j < act.size(); ++j) {
            const double det = act[i].nx * act[j].ny - act[i].ny * act[j].nx;
            if (std::fabs(det) < 1e-9) continue;
            const double li = (gx * act[j].ny - gy * act[j].nx) / det;
            const double lj = (act[i].nx * gy - act[i].ny * gx) / det;
            if (li >= -1e-6 && lj >= -1e-6) best = 0.0;
        }
    }
    return best;
}

}  // namespace oracle
