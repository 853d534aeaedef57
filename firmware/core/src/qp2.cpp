// SPDX-License-Identifier: MIT
// Incremental exact solver for the 2-variable QP (see qp2.hpp and docs/qp.md).
//
// Invariant: after row i, (x, y) is the optimum over the box and the kept rows 0..i. When row i
// is violated, the new optimum lies on its boundary line (convexity), so it is the projection of
// the target onto that line, clamped to the interval the box and kept rows leave on the line.
#include "earshot/qp/qp2.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"

namespace earshot::qp {
namespace {

constexpr float kInfinity = 3.0e38f;

struct Rows {
    float nx[kMaxHalfPlanes];
    float ny[kMaxHalfPlanes];
    float b[kMaxHalfPlanes];
    float norm2[kMaxHalfPlanes];
};

[[nodiscard]] bool finiteProblem(const Problem& p) {
    if (!math::isFinite(p.target) || !math::isFinite(p.weight) || !math::isFinite(p.lower) ||
        !math::isFinite(p.upper)) {
        return false;
    }
    for (int i = 0; i < p.count; ++i) {
        const HalfPlane& r = p.rows[static_cast<unsigned>(i)];
        if (!math::isFinite(r.normal) || !math::isFinite(r.offset)) {
            return false;
        }
    }
    return true;
}

/// Narrows [lo, hi] by the box along one axis of the line p0 + t d. Returns false if empty.
[[nodiscard]] bool narrowByAxis(float p0, float d, float lower, float upper, const Tolerances& tol,
                                float& lo, float& hi) {
    if (std::fabs(d) <= tol.parallel) {
        return p0 >= lower - tol.feasibility && p0 <= upper + tol.feasibility;
    }
    const float inv = 1.0f / d;
    const float t1 = (lower - p0) * inv;
    const float t2 = (upper - p0) * inv;
    lo = std::fmax(lo, std::fmin(t1, t2));
    hi = std::fmin(hi, std::fmax(t1, t2));
    return true;
}

}  // namespace

float cost(const Problem& problem, const Vec2f& u) {
    const Vec2f e = u - problem.target;
    return problem.weight.x() * e.x() * e.x() + problem.weight.y() * e.y() * e.y();
}

Result solve(const Problem& problem, const Tolerances& tol) {
    Result result;
    const bool validShape = problem.count >= 0 && problem.count <= kMaxHalfPlanes;
    const bool valid = validShape && finiteProblem(problem) && problem.weight.x() > 0.0f &&
                       problem.weight.y() > 0.0f && problem.lower.x() <= problem.upper.x() &&
                       problem.lower.y() <= problem.upper.y();
    if (!valid) {
        result.status = Status::InvalidInput;
        // Fallback: the clamped target if usable, else the box point nearest zero (if the box is).
        const bool boxOk = math::isFinite(problem.lower) && math::isFinite(problem.upper) &&
                           problem.lower.x() <= problem.upper.x() && problem.lower.y() <= problem.upper.y();
        const Vec2f lo = boxOk ? problem.lower : Vec2f::Zero();
        const Vec2f hi = boxOk ? problem.upper : Vec2f::Zero();
        const Vec2f base = math::isFinite(problem.target) ? problem.target : Vec2f::Zero();
        result.u = Vec2f(math::clampFinite(base.x(), lo.x(), hi.x()), math::clampFinite(base.y(), lo.y(), hi.y()));
        return result;
    }

    // Work in the weighted space z = sqrt(W) u, where the cost is a plain squared distance.
    const bool weighted = problem.weight.x() != 1.0f || problem.weight.y() != 1.0f;
    const float sx = weighted ? std::sqrt(problem.weight.x()) : 1.0f;
    const float sy = weighted ? std::sqrt(problem.weight.y()) : 1.0f;
    const float tx = problem.target.x() * sx;
    const float ty = problem.target.y() * sy;
    const float lox = problem.lower.x() * sx;
    const float hix = problem.upper.x() * sx;
    const float loy = problem.lower.y() * sy;
    const float hiy = problem.upper.y() * sy;

    const int m = problem.count;
    Rows rows;
    for (int i = 0; i < m; ++i) {
        const HalfPlane& r = problem.rows[static_cast<unsigned>(i)];
        const float nx = weighted ? r.normal.x() / sx : r.normal.x();
        const float ny = weighted ? r.normal.y() / sy : r.normal.y();
        rows.nx[i] = nx;
        rows.ny[i] = ny;
        rows.b[i] = r.offset;
        rows.norm2[i] = nx * nx + ny * ny;
    }

    const float feas2 = tol.feasibility * tol.feasibility;
    const float par2 = tol.parallel * tol.parallel;
    const float zero2 = tol.zeroNorm * tol.zeroNorm;

    float x = math::clampFinite(tx, lox, hix);
    float y = math::clampFinite(ty, loy, hiy);
    std::uint32_t keptMask = 0;  // rows that constrain later lines (not dropped, not zero)

    for (int i = 0; i < m; ++i) {
        const float nx = rows.nx[i];
        const float ny = rows.ny[i];
        const float b = rows.b[i];
        const float n2 = rows.norm2[i];
        const std::uint32_t bit = 1u << static_cast<unsigned>(i);

        if (n2 <= zero2) {
            // 0 . u >= b holds everywhere or nowhere.
            if (b > tol.feasibility) {
                result.droppedMask |= bit;
                ++result.dropped;
            }
            continue;
        }
        const float slack = nx * x + ny * y - b;
        if (slack >= 0.0f || slack * slack <= feas2 * n2) {
            keptMask |= bit;
            continue;
        }

        // The optimum moves onto the line n . z = b: z = p0 + t d with unit n and d.
        const float invNorm = 1.0f / std::sqrt(n2);
        const float ux = nx * invNorm;
        const float uy = ny * invNorm;
        const float bn = b * invNorm;
        const float p0x = ux * bn;
        const float p0y = uy * bn;
        const float dx = -uy;
        const float dy = ux;

        float lo = -kInfinity;
        float hi = kInfinity;
        bool feasible = narrowByAxis(p0x, dx, lox, hix, tol, lo, hi) &&
                        narrowByAxis(p0y, dy, loy, hiy, tol, lo, hi);
        for (int j = 0; feasible && j < i; ++j) {
            if ((keptMask & (1u << static_cast<unsigned>(j))) == 0u) {
                continue;
            }
            // Row j on the line: (n_j . d) t >= b_j - n_j . p0.
            const float nd = rows.nx[j] * dx + rows.ny[j] * dy;
            const float gap = rows.b[j] - (rows.nx[j] * p0x + rows.ny[j] * p0y);
            if (nd * nd <= par2 * rows.norm2[j]) {
                // Parallel: the whole line satisfies row j or none of it does.
                feasible = gap <= 0.0f || gap * gap <= feas2 * rows.norm2[j];
                continue;
            }
            const float t = gap / nd;
            if (nd > 0.0f) {
                lo = std::fmax(lo, t);
            } else {
                hi = std::fmin(hi, t);
            }
        }
        if (feasible && lo > hi) {
            // A sliver below tolerance is a touching vertex, not infeasibility.
            if (lo - hi <= tol.feasibility) {
                const float mid = 0.5f * (lo + hi);
                lo = mid;
                hi = mid;
            } else {
                feasible = false;
            }
        }
        if (!feasible) {
            result.droppedMask |= bit;
            ++result.dropped;
            continue;
        }
        const float tStar = (tx - p0x) * dx + (ty - p0y) * dy;
        const float t = tStar < lo ? lo : (tStar > hi ? hi : tStar);
        x = p0x + t * dx;
        y = p0y + t * dy;
        keptMask |= bit;
    }

    // Back to u, and inside the box exactly (the line solution is inside up to rounding).
    const float uxOut = weighted ? x / sx : x;
    const float uyOut = weighted ? y / sy : y;
    result.u = Vec2f(math::clampFinite(uxOut, problem.lower.x(), problem.upper.x()),
                     math::clampFinite(uyOut, problem.lower.y(), problem.upper.y()));
    result.status = result.dropped == 0 ? Status::Optimal : Status::Infeasible;
    return result;
}

}  // namespace earshot::qp
