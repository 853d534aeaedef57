// SPDX-License-Identifier: MIT
// Incremental exact solver for the 2-variable QP (see qp2.hpp and docs/qp.md).
//
// Invariant: after row i, (x, y) is the optimum over the box and the kept rows 0..i. When row i
// is violated, the new optimum lies on its boundary line (convexity), so it is the projection of
// the target onto that line, clamped to the interval the box and kept rows leave on the line.
#include "earshot/qp/qp2.hpp"

#include <cmath>
#include <cstdint>

#include "earshot/math/scalar.hpp"
#include "exact_arithmetic.hpp"
#include "portable_rows.hpp"
#include "row_kernel.hpp"
#include "sse_rows.hpp"

namespace earshot::qp {
namespace {

/// Narrows [tLo, tHi] by the box along one axis of the line p0 + t d (|d|^2 = dNorm2), noting
/// which box side set each end. False if the line misses the box.
[[nodiscard]] [[gnu::always_inline]] inline bool narrowByAxis(float p0, float d, float lower, float upper,
                                                              int lowerSide, int upperSide, float dNorm2,
                                                              const Tolerances& tol, float& tLo, float& tHi, int& loBy,
                                                              int& hiBy) {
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

/// x clamped to [lo, hi] for finite, validated data, as min/max selects: whether the target lies
/// outside the box is a coin flip the branch predictor would lose a third of the time.
[[nodiscard]] [[gnu::always_inline]] inline float clampBranchFree(float x, float lo, float hi) {
    const float below = x > hi ? hi : x;
    return below < lo ? lo : below;
}

/// The widest row kernel this target has.
#if EARSHOT_QP_HAVE_SSE
using FastRows = SseRows;
#else
using FastRows = PortableRows;
#endif

/// Rows from which the solver takes the most violated row first: that row is usually on the
/// optimum, so the point moves fewer times and each move scans fewer kept rows. With fewer rows
/// the extra pass costs about what it saves.
constexpr int kLeadFromRows = 8;
/// Rows from which solve() uses the four-row kernel (where there is one): below that the
/// row-at-a-time kernel has the shorter dependency chain. Both give the same bits.
constexpr int kWideFromRows = 8;

/// What one incremental pass leaves: the point, which rows it dropped or ignores, and the two
/// lines that fix the point (for the vertex refinement).
struct PassState {
    float x = 0.0f;
    float y = 0.0f;
    std::uint32_t ignored = 0;  ///< rows that constrain no line: dropped, or zero rows
    std::uint32_t droppedMask = 0;
    int dropped = 0;
    int lastLine = kNoBound;   ///< row whose line holds the point
    int lastBound = kNoBound;  ///< the row or box side that fixes the point on that line
    bool overflow = false;
};

/// The data of one solve in the space where the cost is a plain squared distance to (tx, ty).
struct Scaled {
    float tx, ty, lox, hix, loy, hiy;
};

/// Row i is violated at the current point: the new optimum over the box and the rows kept so far
/// (`before`, less the ignored ones) lies on row i's line, or row i cannot hold and is dropped.
template <class Rows>
[[gnu::always_inline]] inline void takeRow(const Rows& kernel, const Scaled& d, const Tolerances& tol, int i,
                                           std::uint32_t before, PassState& st) {
    const float nx = kernel.nx(i);
    const float ny = kernel.ny(i);
    const float b = kernel.offset(i);
    const float n2 = kernel.norm2(i);
    const std::uint32_t bit = 1u << static_cast<unsigned>(i);
    if (n2 <= tol.zeroNorm * tol.zeroNorm) {
        // 0 . u >= b holds everywhere or nowhere.
        if (b > tol.feasibility) {
            st.droppedMask |= bit;
            ++st.dropped;
        }
        st.ignored |= bit;
        return;
    }
    // The optimum moves onto the line n . z = b, parametrised as z = p0 + t d with p0 = n b/|n|^2
    // its point nearest the origin and d = perp(n) unnormalised (|d|^2 = n2): no square root.
    // (p0 rather than the target's projection: p0 is small and exact to an ulp, and every kept
    // row's bound on t inherits its error amplified by |n_j| / |n_j . d|.)
    const float scale = b / n2;
    const Line line{nx * scale,
                    ny * scale,
                    -ny,
                    nx,
                    tol.parallel * tol.parallel * n2,
                    tol.feasibility * tol.feasibility,
                    tol.zeroNorm * tol.zeroNorm};
    Interval range;
    const bool meetsX = narrowByAxis(line.p0x, line.dx, d.lox, d.hix, kBoxLowerX, kBoxUpperX, n2, tol, range.lo,
                                     range.hi, range.loBy, range.hiBy);
    const bool meetsY = narrowByAxis(line.p0y, line.dy, d.loy, d.hiy, kBoxLowerY, kBoxUpperY, n2, tol, range.lo,
                                     range.hi, range.loBy, range.hiBy);
    bool feasible = meetsX && meetsY;
    const std::uint32_t kept = before & ~st.ignored;
    if (!kernel.narrow(kept, line, range)) {
        feasible = false;
    }
    // Empty interval? A sliver thinner than the tolerance is a touching vertex.
    bool sliver = false;
    if (feasible && range.lo > range.hi) {
        sliver = (range.lo - range.hi) * std::sqrt(n2) <= tol.feasibility;  // width in distance units
        feasible = sliver;
    }
    if (!feasible) {
        st.droppedMask |= bit;
        ++st.dropped;
        st.ignored |= bit;
        return;
    }
    // The target's projection onto the line, t* = (target - p0) . d / |d|^2, clamped to the
    // interval (selects: which end binds is a coin flip).
    const float tStar = ((d.tx - line.p0x) * line.dx + (d.ty - line.p0y) * line.dy) / n2;
    const bool clampLo = !sliver && tStar < range.lo;
    const bool clampHi = !sliver && !clampLo && tStar > range.hi;
    float t = clampHi ? range.hi : tStar;
    t = clampLo ? range.lo : t;
    t = sliver ? 0.5f * (range.lo + range.hi) : t;
    int boundBy = clampHi ? range.hiBy : kNoBound;
    boundBy = clampLo ? range.loBy : boundBy;
    st.x = line.p0x + t * line.dx;
    st.y = line.p0y + t * line.dy;
    // Overflow: the data lie outside the range the solver computes in (docs/qp.md).
    st.overflow = !(st.x - st.x == 0.0f && st.y - st.y == 0.0f);
    st.lastLine = i;
    st.lastBound = boundBy;
}

/// One pass: row `lead` first (if >= 0), then every row the point violates, in the given order.
/// Any violation, however small, moves the point: skipping violations below the tolerance would
/// let a nearly parallel row shift the optimum by tol / sin(angle).
template <class Rows>
[[gnu::always_inline]] inline PassState runPass(const Rows& kernel, const Scaled& d, const Tolerances& tol, int m,
                                                int lead, float boxX, float boxY) {
    PassState st;
    st.x = boxX;  // the optimum over the box alone
    st.y = boxY;
    const std::uint32_t leadBit = lead >= 0 ? 1u << static_cast<unsigned>(lead) : 0u;
    // One call site for takeRow (so it inlines): the lead row, then the violated ones in order.
    int i = lead >= 0 ? lead : kernel.firstViolated(0, st.x, st.y, 0u);
    while (i < m) {
        const std::uint32_t before = i == lead ? 0u : ((1u << static_cast<unsigned>(i)) - 1u) | leadBit;
        takeRow(kernel, d, tol, i, before, st);
        if (st.overflow) {
            break;
        }
        i = kernel.firstViolated(i == lead ? 0 : i + 1, st.x, st.y, leadBit);
    }
    return st;
}

/// The solver proper. `rows` and the box are in the space where the cost is a plain distance;
/// `problem` supplies the unscaled data for the vertex refinement. Instantiated per kernel, and
/// per weighting: the unweighted path (the filter's default) carries no scaling at all.
template <class Rows, bool kWeighted>
Result solveScaled(const ProblemView& problem, const HalfPlane* rows, float sx, float sy, const Tolerances& tol) {
    Rows kernel;
    if (!kernel.prepare(rows, problem.count, tol.zeroNorm * tol.zeroNorm)) {
        return invalidResult(problem);
    }
    const Scaled d = kWeighted ? Scaled{problem.target.x() * sx, problem.target.y() * sy, problem.lower.x() * sx,
                                        problem.upper.x() * sx,  problem.lower.y() * sy,  problem.upper.y() * sy}
                               : Scaled{problem.target.x(), problem.target.y(), problem.lower.x(),
                                        problem.upper.x(),  problem.lower.y(),  problem.upper.y()};
    const int m = problem.count;
    // The most violated row first: for a feasible problem the optimum does not depend on the
    // order, and it is usually on that row's line. If that pass drops a row, the problem is
    // infeasible (up to tolerance) and the documented fallback depends on the given order, so
    // the solve is redone in that order.
    const float boxX = clampBranchFree(d.tx, d.lox, d.hix);
    const float boxY = clampBranchFree(d.ty, d.loy, d.hiy);
    const int lead = m >= kLeadFromRows ? kernel.mostViolated(boxX, boxY) : -1;
    PassState st;
    for (int order = lead; /* at most twice */; order = -1) {
        st = runPass(kernel, d, tol, m, order, boxX, boxY);
        if (order < 0 || st.dropped == 0 || st.overflow) {
            break;
        }
    }
    if (st.overflow) {
        return invalidResult(problem);
    }

    // Back to u, and inside the box exactly (the line solution is inside up to rounding).
    float uxOut = kWeighted ? st.x / sx : st.x;
    float uyOut = kWeighted ? st.y / sy : st.y;
    (void)sx;
    (void)sy;
    if (st.lastBound != kNoBound) {
        // The optimum is the vertex of two lines: the last row moved onto and the row or box side
        // that clamped it there. When they are nearly parallel, the float path above loses
        // accuracy as 1/sin(angle); recompute the vertex from the original data with error-free
        // products (Cramer's rule), accurate to a few ulp at any angle. Branch-free up to that
        // rare case: which lines meet is data the predictor cannot learn.
        const HalfPlane& a = problem.rows[st.lastLine];
        const int bound = st.lastBound;
        const bool onRow = bound >= 0;
        const bool xSide = (bound == kBoxLowerX) | (bound == kBoxUpperX);
        const bool lowerSide = (bound == kBoxLowerX) | (bound == kBoxLowerY);
        const float boxOffset = xSide ? (lowerSide ? problem.lower.x() : problem.upper.x())
                                      : (lowerSide ? problem.lower.y() : problem.upper.y());
        const HalfPlane& row = problem.rows[onRow ? bound : st.lastLine];
        const float cnx = onRow ? row.normal.x() : (xSide ? 1.0f : 0.0f);
        const float cny = onRow ? row.normal.y() : (xSide ? 0.0f : 1.0f);
        const float cb = onRow ? row.offset : boxOffset;
        const float anx = a.normal.x();
        const float any = a.normal.y();
        const float roughDet = anx * cny - any * cnx;
        const float norms2 = (anx * anx + any * any) * (cnx * cnx + cny * cny);
        // Refine only when sin(angle) < 0.1: elsewhere the float path is already accurate.
        if (roughDet * roughDet < 0.01f * norms2) {
            const float det = differenceOfProducts(anx, cny, any, cnx);
            if (det != 0.0f) {
                const float vx = differenceOfProducts(a.offset, cny, any, cb) / det;
                const float vy = differenceOfProducts(anx, cb, a.offset, cnx) / det;
                const float scale = std::fabs(uxOut) + std::fabs(uyOut) + 1.0f;
                // Accept only a refinement, never a different point (guards against a stale bound).
                if (std::fabs(vx - uxOut) + std::fabs(vy - uyOut) <= 1e-2f * scale) {
                    uxOut = vx;
                    uyOut = vy;
                }
            }
        }
    }
    Result result;
    result.u = Vec2f(clampBranchFree(uxOut, problem.lower.x(), problem.upper.x()),
                     clampBranchFree(uyOut, problem.lower.y(), problem.upper.y()));
    result.droppedMask = st.droppedMask;
    result.dropped = st.dropped;
    result.status = st.dropped == 0 ? Status::Optimal : Status::Infeasible;
    return result;
}

/// Weighted: z = sqrt(W) u turns the cost into a plain distance; rows scale by 1/sqrt(W). Kept
/// out of line so the unweighted path does not reserve the scaled copy's stack.
template <class Rows>
[[gnu::noinline]] Result solveWeighted(const ProblemView& problem, const Tolerances& tol) {
    const float sx = std::sqrt(problem.weight.x());
    const float sy = std::sqrt(problem.weight.y());
    HalfPlane scaled[kMaxSupportedRows];
    for (int i = 0; i < problem.count; ++i) {
        const HalfPlane& r = problem.rows[i];
        scaled[i] = {Vec2f(r.normal.x() / sx, r.normal.y() / sy), r.offset};
    }
    return solveScaled<Rows, true>(problem, scaled, sx, sy, tol);
}

template <class Rows>
Result solveWith(const ProblemView& problem, const Tolerances& tol) {
    // Magnitudes above 1e18 would overflow products inside the solve: treat them as invalid.
    // |x| <= kRange is also false for NaN and infinity, so this is the finiteness check too
    // (and w <= kRange with w > 0 below, for the weights).
    // Bitwise & on plain comparisons rather than &&: one branch, not twenty well-predicted ones.
    constexpr float kRange = 1e18f;
    const float tx = problem.target.x();
    const float ty = problem.target.y();
    const float wx = problem.weight.x();
    const float wy = problem.weight.y();
    const float lx = problem.lower.x();
    const float ly = problem.lower.y();
    const float ux = problem.upper.x();
    const float uy = problem.upper.y();
    const float atx = std::fabs(tx);
    const float aty = std::fabs(ty);
    const float alx = std::fabs(lx);
    const float aly = std::fabs(ly);
    const float aux = std::fabs(ux);
    const float auy = std::fabs(uy);
    const bool finite = (atx <= kRange) & (aty <= kRange) & (alx <= kRange) & (aly <= kRange) & (aux <= kRange) &
                        (auy <= kRange) & (wx <= kRange) & (wy <= kRange);
    const bool valid = finite & (problem.count >= 0) & (problem.count <= problem.capacity) &
                       (problem.capacity <= kMaxSupportedRows) & (problem.rows != nullptr) & (wx > 0.0f) & (wy > 0.0f) &
                       (lx <= ux) & (ly <= uy);
    if (!valid) {
        return invalidResult(problem);
    }
    if ((wx == 1.0f) & (wy == 1.0f)) {
        return solveScaled<Rows, false>(problem, problem.rows, 1.0f, 1.0f, tol);  // the filter's default
    }
    return solveWeighted<Rows>(problem, tol);
}

}  // namespace

Result solve(const ProblemView& problem, const Tolerances& tol) {
#if EARSHOT_QP_HAVE_SSE
    if (problem.count < kWideFromRows) {
        return solveWith<PortableRows>(problem, tol);
    }
#endif
    return solveWith<FastRows>(problem, tol);
}

namespace detail {
Result solvePortable(const ProblemView& problem, const Tolerances& tol) {
    return solveWith<PortableRows>(problem, tol);
}
Result solveWide(const ProblemView& problem, const Tolerances& tol) { return solveWith<FastRows>(problem, tol); }
}  // namespace detail

}  // namespace earshot::qp
