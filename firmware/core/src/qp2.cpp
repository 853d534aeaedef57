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

/// Narrows [tLo, tHi] by the box along one axis of the line p0 + t d (|d|^2 = dNorm2), noting
/// which box side set each end. False if the line misses the box.
[[nodiscard]] [[gnu::always_inline]] inline bool narrowByAxis(float p0, float d, float lower, float upper,
                                                              int lowerSide, int upperSide, float dNorm2,
                                                              const Tolerances& tol, float& tLo, float& tHi,
                                                              int& loBy, int& hiBy) {
    if (d * d <= tol.parallel * tol.parallel * dNorm2) {
        return p0 >= lower - tol.feasibility && p0 <= upper + tol.feasibility;
    }
    const float inv = 1.0f / d;
    const float atLower = (lower - p0) * inv;
    const float atUpper = (upper - p0) * inv;
    const bool increasing = d > 0.0f;
    const float first = increasing ? atLower : atUpper;
    const float last = increasing ? atUpper : atLower;
    const bool raiseLo = first > tLo;
    const bool dropHi = last < tHi;
    loBy = raiseLo ? (increasing ? lowerSide : upperSide) : loBy;
    hiBy = dropHi ? (increasing ? upperSide : lowerSide) : hiBy;
    tLo = raiseLo ? first : tLo;
    tHi = dropHi ? last : tHi;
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

[[nodiscard]] LineRef lineOf(const ProblemView& p, int index) {
    switch (index) {
        case kBoxLowerX: return {1.0f, 0.0f, p.lower.x()};
        case kBoxUpperX: return {1.0f, 0.0f, p.upper.x()};
        case kBoxLowerY: return {0.0f, 1.0f, p.lower.y()};
        case kBoxUpperY: return {0.0f, 1.0f, p.upper.y()};
        default: {
            const HalfPlane& r = p.rows[index];
            return {r.normal.x(), r.normal.y(), r.offset};
        }
    }
}

}  // namespace

namespace {

Result invalidResult(const ProblemView& problem) {
    Result result;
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

/// The solver proper, in the space where the cost is a plain squared distance to (tx, ty).
/// rows/box are already scaled; `problem` supplies the unscaled data for vertex refinement.
/// Narrows [tLo, tHi] on the line p0 + t d by the kept rows j < count. Returns false when a
/// kept row parallel to the line excludes all of it. Only the (rare, well-predicted) parallel
/// case branches: on random instances the bound updates are coin flips, so they are selects. A
/// row that cannot bound an end contributes NaN to it, which the compare-select ignores.
[[gnu::noinline]] bool narrowByKeptRows(const HalfPlane* rows, const float* norm2, std::uint32_t keptMask,
                                        int count, float p0x, float p0y, float dx, float dy,
                                        float parallelScale, float feas2, float& tLo, float& tHi, int& loBy,
                                        int& hiBy) {
    constexpr float kIgnore[2] = {NAN, 1.0f};
    bool feasible = true;
    float lo = tLo;
    float hi = tHi;
    int loIndex = loBy;
    int hiIndex = hiBy;
    for (int j = 0; j < count; ++j) {
        const unsigned active = (keptMask >> static_cast<unsigned>(j)) & 1u;
        // Row j on the line: (n_j . d) t >= b_j - n_j . p0.
        const float njx = rows[j].normal.x();
        const float njy = rows[j].normal.y();
        const float nd = njx * dx + njy * dy;
        const float gap = rows[j].offset - (njx * p0x + njy * p0y);
        if (nd * nd <= parallelScale * norm2[j]) {
            // Parallel: the whole line satisfies row j (within tolerance) or none of it does.
            if (active != 0u && gap > 0.0f && gap * gap > feas2 * norm2[j]) {
                feasible = false;
            }
            continue;
        }
        const float t = gap / nd;
        const unsigned lower = nd > 0.0f ? 1u : 0u;
        const float loCandidate = t * kIgnore[active & lower];
        const float hiCandidate = t * kIgnore[active & (lower ^ 1u)];
        loIndex = loCandidate > lo ? j : loIndex;
        lo = loCandidate > lo ? loCandidate : lo;
        hiIndex = hiCandidate < hi ? j : hiIndex;
        hi = hiCandidate < hi ? hiCandidate : hi;
    }
    tLo = lo;
    tHi = hi;
    loBy = loIndex;
    hiBy = hiIndex;
    return feasible;
}

/// Instantiated twice: the unweighted path (the filter's default) carries no scaling at all.
template <bool kWeighted>
Result solveScaled(const ProblemView& problem, const HalfPlane* rows, float sx, float sy, const Tolerances& tol) {
    Result result;
    constexpr bool weighted = kWeighted;
    const float tx = kWeighted ? problem.target.x() * sx : problem.target.x();
    const float ty = kWeighted ? problem.target.y() * sy : problem.target.y();
    const float lox = kWeighted ? problem.lower.x() * sx : problem.lower.x();
    const float hix = kWeighted ? problem.upper.x() * sx : problem.upper.x();
    const float loy = kWeighted ? problem.lower.y() * sy : problem.lower.y();
    const float hiy = kWeighted ? problem.upper.y() * sy : problem.upper.y();
    const int m = problem.count;

    const float feas2 = tol.feasibility * tol.feasibility;
    const float par2 = tol.parallel * tol.parallel;
    const float zero2 = tol.zeroNorm * tol.zeroNorm;

    float x = math::clampFinite(tx, lox, hix);
    float y = math::clampFinite(ty, loy, hiy);
    std::uint32_t keptMask = 0;  // rows that constrain later lines (not dropped, not zero)
    int lastLine = kNoBound;     // row whose line holds the final point
    int lastBound = kNoBound;    // the row or box side that fixes the point on that line
    float norm2[kMaxSupportedRows];  // |n_i|^2, filled as rows are reached

    for (int i = 0; i < m; ++i) {
        const HalfPlane& row = rows[i];
        const float nx = row.normal.x();
        const float ny = row.normal.y();
        const float b = row.offset;
        const float n2 = nx * nx + ny * ny;
        norm2[i] = n2;
        // One compare rejects NaN, infinity and magnitudes above ~1e19 (whose squares overflow).
        // Checked lazily: the invalid-input fallback does not depend on the rows.
        if (!(n2 + b * b < kInfinity)) {
            return invalidResult(problem);
        }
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

        // The optimum moves onto the line n . z = b, parametrised as z = p0 + t d with p0 its
        // point nearest the origin and d = perp(n) unnormalised (|d|^2 = n2): no square root,
        // and bounds on t stay fractions until the one division that places the point.
        const float scale = b / n2;
        const float p0x = nx * scale;
        const float p0y = ny * scale;
        const float dx = -ny;
        const float dy = nx;

        float tLo = -kInfinity;
        float tHi = kInfinity;
        int loBy = kNoBound;
        int hiBy = kNoBound;
        bool feasible = narrowByAxis(p0x, dx, lox, hix, kBoxLowerX, kBoxUpperX, n2, tol, tLo, tHi, loBy, hiBy) &&
                        narrowByAxis(p0y, dy, loy, hiy, kBoxLowerY, kBoxUpperY, n2, tol, tLo, tHi, loBy, hiBy);
        // Kept rows on the line (a separate function: the loop gets the registers to itself).
        if (!narrowByKeptRows(rows, norm2, keptMask, i, p0x, p0y, dx, dy, par2 * n2, feas2, tLo, tHi, loBy, hiBy)) {
            feasible = false;
        }
        // Empty interval? A sliver thinner than the tolerance is a touching vertex.
        bool sliver = false;
        if (feasible && tLo > tHi) {
            sliver = (tLo - tHi) * std::sqrt(n2) <= tol.feasibility;  // width in distance units
            feasible = sliver;
        }
        if (!feasible) {
            result.droppedMask |= bit;
            ++result.dropped;
            continue;
        }
        // Projection of the target onto the line, t* = (target - p0) . d / |d|^2, clamped.
        const float tStar = ((tx - p0x) * dx + (ty - p0y) * dy) / n2;
        float t = tStar;
        int boundBy = kNoBound;
        if (sliver) {
            t = 0.5f * (tLo + tHi);
        } else if (tStar < tLo) {
            t = tLo;
            boundBy = loBy;
        } else if (tStar > tHi) {
            t = tHi;
            boundBy = hiBy;
        }
        x = p0x + t * dx;
        y = p0y + t * dy;
        if (!(x - x == 0.0f && y - y == 0.0f)) {
            // Overflow: the data lie outside the range the solver computes in (docs/qp.md).
            return invalidResult(problem);
        }
        keptMask |= bit;
        lastLine = i;
        lastBound = boundBy;
    }

    // Back to u, and inside the box exactly (the line solution is inside up to rounding).
    float uxOut = weighted ? x / sx : x;
    float uyOut = weighted ? y / sy : y;
    (void)sx;
    (void)sy;
    if (lastLine != kNoBound && lastBound != kNoBound) {
        // The optimum is the vertex of two lines. When they are nearly parallel, the float path
        // above loses accuracy as 1/sin(angle); recompute the vertex from the original data
        // with error-free products (Cramer's rule), accurate to a few ulp at any angle.
        const LineRef a = lineOf(problem, lastLine);
        const LineRef c = lineOf(problem, lastBound);
        const float roughDet = a.nx * c.ny - a.ny * c.nx;
        const float norms2 = (a.nx * a.nx + a.ny * a.ny) * (c.nx * c.nx + c.ny * c.ny);
        // Refine only when sin(angle) < 0.1: elsewhere the float path is already accurate.
        const float det = roughDet * roughDet < 0.01f * norms2 ? differenceOfProducts(a.nx, c.ny, a.ny, c.nx) : 0.0f;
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

/// Weighted: z = sqrt(W) u turns the cost into a plain distance; rows scale by 1/sqrt(W). Kept
/// out of line so the unweighted path does not reserve the scaled copy's stack.
[[gnu::noinline]] Result solveWeighted(const ProblemView& problem, const Tolerances& tol) {
    const float sx = std::sqrt(problem.weight.x());
    const float sy = std::sqrt(problem.weight.y());
    HalfPlane scaled[kMaxSupportedRows];
    for (int i = 0; i < problem.count; ++i) {
        const HalfPlane& r = problem.rows[i];
        scaled[i] = {Vec2f(r.normal.x() / sx, r.normal.y() / sy), r.offset};
    }
    return solveScaled<true>(problem, scaled, sx, sy, tol);
}

}  // namespace

Result solve(const ProblemView& problem, const Tolerances& tol) {
    // Magnitudes above 1e18 would overflow products inside the solve: treat them as invalid.
    // |x| <= kRange is also false for NaN and infinity, so this is the finiteness check too.
    constexpr float kRange = 1e18f;
    const bool inRange = std::fabs(problem.target.x()) <= kRange && std::fabs(problem.target.y()) <= kRange &&
                         std::fabs(problem.lower.x()) <= kRange && std::fabs(problem.lower.y()) <= kRange &&
                         std::fabs(problem.upper.x()) <= kRange && std::fabs(problem.upper.y()) <= kRange &&
                         problem.weight.x() <= kRange && problem.weight.y() <= kRange;
    const bool valid = inRange && problem.count >= 0 && problem.count <= problem.capacity &&
                       problem.capacity <= kMaxSupportedRows && problem.rows != nullptr &&
                       problem.weight.x() > 0.0f && problem.weight.y() > 0.0f &&
                       problem.lower.x() <= problem.upper.x() && problem.lower.y() <= problem.upper.y();
    if (!valid) {
        return invalidResult(problem);
    }
    if (problem.weight.x() == 1.0f && problem.weight.y() == 1.0f) {
        return solveScaled<false>(problem, problem.rows, 1.0f, 1.0f, tol);  // the filter's default
    }
    return solveWeighted(problem, tol);
}

}  // namespace earshot::qp
