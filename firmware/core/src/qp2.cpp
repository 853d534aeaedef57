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
/// Also records which side set each end (lowerSide/upperSide codes) for vertex refinement.
[[nodiscard]] bool narrowByAxis(float p0, float d, float lower, float upper, int lowerSide, int upperSide,
                                const Tolerances& tol, float& lo, float& hi, int& loBy, int& hiBy) {
    if (std::fabs(d) <= tol.parallel) {
        return p0 >= lower - tol.feasibility && p0 <= upper + tol.feasibility;
    }
    const float inv = 1.0f / d;
    const float tLower = (lower - p0) * inv;
    const float tUpper = (upper - p0) * inv;
    const bool increasing = d > 0.0f;
    const float tMin = increasing ? tLower : tUpper;
    const float tMax = increasing ? tUpper : tLower;
    if (tMin > lo) {
        lo = tMin;
        loBy = increasing ? lowerSide : upperSide;
    }
    if (tMax < hi) {
        hi = tMax;
        hiBy = increasing ? upperSide : lowerSide;
    }
    return true;
}

// Error-free transformations (Dekker/Knuth), exact under IEEE float with no FMA contraction.
struct FloatPair {
    float hi;
    float lo;
};

[[nodiscard]] FloatPair twoSum(float a, float b) {
    const float s = a + b;
    const float bb = s - a;
    return {s, (a - (s - bb)) + (b - bb)};
}

[[nodiscard]] FloatPair twoProduct(float a, float b) {
    constexpr float kSplitter = 4097.0f;  // 2^12 + 1 splits a 24-bit significand in halves
    const float p = a * b;
    const float ca = kSplitter * a;
    const float ah = ca - (ca - a);
    const float al = a - ah;
    const float cb = kSplitter * b;
    const float bh = cb - (cb - b);
    const float bl = b - bh;
    return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}

/// a*b - c*d to about one rounding, even under cancellation (Kahan's 2x2 determinant trick).
[[nodiscard]] float differenceOfProducts(float a, float b, float c, float d) {
    const FloatPair x = twoProduct(a, b);
    const FloatPair y = twoProduct(c, d);
    const FloatPair s = twoSum(x.hi, -y.hi);
    return s.hi + (s.lo + (x.lo - y.lo));
}

/// A constraint line in the original (unweighted) u-space: n . u = b.
struct LineRef {
    float nx;
    float ny;
    float b;
};

// Box sides encoded as negative "row" indices for vertex tracking.
constexpr int kNoBound = -1;
constexpr int kBoxLowerX = -2;
constexpr int kBoxUpperX = -3;
constexpr int kBoxLowerY = -4;
constexpr int kBoxUpperY = -5;

[[nodiscard]] LineRef lineOf(const Problem& p, int index) {
    switch (index) {
        case kBoxLowerX: return {1.0f, 0.0f, p.lower.x()};
        case kBoxUpperX: return {1.0f, 0.0f, p.upper.x()};
        case kBoxLowerY: return {0.0f, 1.0f, p.lower.y()};
        case kBoxUpperY: return {0.0f, 1.0f, p.upper.y()};
        default: {
            const HalfPlane& r = p.rows[static_cast<unsigned>(index)];
            return {r.normal.x(), r.normal.y(), r.offset};
        }
    }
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
    int lastLine = kNoBound;     // row whose line holds the final point
    int lastBound = kNoBound;    // the row or box side that fixes the point on that line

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
        // Any violation, however small, moves the point: skipping violations below the
        // tolerance would let a nearly parallel row shift the optimum by tol / sin(angle).
        const float slack = nx * x + ny * y - b;
        if (slack >= 0.0f) {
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
        int loBy = kNoBound;
        int hiBy = kNoBound;
        bool feasible = narrowByAxis(p0x, dx, lox, hix, kBoxLowerX, kBoxUpperX, tol, lo, hi, loBy, hiBy) &&
                        narrowByAxis(p0y, dy, loy, hiy, kBoxLowerY, kBoxUpperY, tol, lo, hi, loBy, hiBy);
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
                if (t > lo) {
                    lo = t;
                    loBy = j;
                }
            } else if (t < hi) {
                hi = t;
                hiBy = j;
            }
        }
        if (feasible && lo > hi) {
            // A sliver below tolerance is a touching vertex, not infeasibility.
            if (lo - hi <= tol.feasibility) {
                const float mid = 0.5f * (lo + hi);
                lo = mid;
                hi = mid;
                loBy = kNoBound;
                hiBy = kNoBound;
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
        lastLine = i;
        lastBound = tStar < lo ? loBy : (tStar > hi ? hiBy : kNoBound);
    }

    // Back to u, and inside the box exactly (the line solution is inside up to rounding).
    float uxOut = weighted ? x / sx : x;
    float uyOut = weighted ? y / sy : y;
    if (lastLine != kNoBound && lastBound != kNoBound) {
        // The optimum is the vertex of two lines. When they are nearly parallel, the float path
        // above loses accuracy as 1/sin(angle); recompute the vertex from the original data
        // with error-free products (Cramer's rule), accurate to a few ulp at any angle.
        const LineRef a = lineOf(problem, lastLine);
        const LineRef c = lineOf(problem, lastBound);
        const float det = differenceOfProducts(a.nx, c.ny, a.ny, c.nx);
        if (det != 0.0f) {
            const float vx = differenceOfProducts(a.b, c.ny, a.ny, c.b) / det;
            const float vy = differenceOfProducts(a.nx, c.b, a.b, c.nx) / det;
            const float scale = std::fabs(uxOut) + std::fabs(uyOut) + 1.0f;
            // Accept only a refinement, never a different point (guards against a stale bound).
            if (std::fabs(vx - uxOut) + std::fabs(vy - uyOut) <= 1e-2f * scale) {
                uxOut = vx;
                uyOut = vy;
            }
        }
    }
    result.u = Vec2f(math::clampFinite(uxOut, problem.lower.x(), problem.upper.x()),
                     math::clampFinite(uyOut, problem.lower.y(), problem.upper.y()));
    result.status = result.dropped == 0 ? Status::Optimal : Status::Infeasible;
    return result;
}

}  // namespace earshot::qp
