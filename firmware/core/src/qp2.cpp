// SPDX-License-Identifier: MIT
// Incremental exact solver for the 2-variable QP (see qp2.hpp and docs/qp.md).
//
// Invariant: after row i, (x, y) is the optimum over the box and the kept rows 0..i. When row i
// is violated, the new optimum lies on its boundary line (convexity), so it is the projection of
// the target onto that line, clamped to the interval the box and kept rows leave on the line.
#include "earshot/qp/qp2.hpp"

#include <cmath>
#include <cstddef>

#if defined(__SSE2__) && !defined(EARSHOT_QP_PORTABLE_ONLY)
#include <emmintrin.h>
#define EARSHOT_QP_HAVE_SSE 1
#else
#define EARSHOT_QP_HAVE_SSE 0
#endif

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

// Box sides encoded as negative "row" indices for vertex tracking.
constexpr int kNoBound = -1;
constexpr int kBoxLowerX = -2;
constexpr int kBoxUpperX = -3;
constexpr int kBoxLowerY = -4;
constexpr int kBoxUpperY = -5;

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

/// x clamped to [lo, hi] for finite, validated data, as min/max selects: whether the target lies
/// outside the box is a coin flip the branch predictor would lose a third of the time.
[[nodiscard]] [[gnu::always_inline]] inline float clampBranchFree(float x, float lo, float hi) {
    const float below = x > hi ? hi : x;
    return below < lo ? lo : below;
}

// ---------------------------------------------------------------------------------------------
// Row kernels. The solver's two inner loops, "find the next row the point violates" and "narrow
// the interval on a line by the kept rows", run over the rows through one of two kernels with
// the same arithmetic: PortableRows, one row at a time (the MCU's), and SseRows, four rows per
// step (x86-64 hosts). Each lane does the same IEEE operations in the same order, and ties go to
// the lowest row index as in the sequential loop, so the two give bit-identical results; a unit
// test holds them to that, which keeps the SIL host and the MCU bit-exact.
// ---------------------------------------------------------------------------------------------

/// The interval [lo, hi] of t on the line p0 + t d, and which row or box side set each end.
struct Interval {
    float lo = -kInfinity;
    float hi = kInfinity;
    int loBy = kNoBound;
    int hiBy = kNoBound;
};

/// The line a move lands on, in the parametrisation the kernels narrow: z = p0 + t d.
struct Line {
    float p0x;
    float p0y;
    float dx;
    float dy;
    float parallelScale;  ///< par^2 |d|^2: row j is parallel when (n_j . d)^2 <= this |n_j|^2
    float feasibility2;   ///< feas^2
    float zero2;          ///< zeroNorm^2: rows with |n_j|^2 <= this constrain no line
};

/// Does the whole-row check one row is kept or rejected by when it is parallel to the line?
/// (The line satisfies it everywhere or nowhere.)
[[nodiscard]] [[gnu::always_inline]] inline bool parallelRowExcludes(float gap, float feas2, float n2) {
    return gap > 0.0f && gap * gap > feas2 * n2;
}

class PortableRows {
public:
    /// Reads the rows in place; false if any row is non-finite or too large to square.
    bool prepare(const HalfPlane* rows, int count, float /*zero2: zero rows are told apart when scanned*/) {
        rows_ = rows;
        count_ = count;
        unsigned bad = 0;
        for (int i = 0; i < count; ++i) {
            const float nx = rows[i].normal.x();
            const float ny = rows[i].normal.y();
            const float b = rows[i].offset;
            // One compare rejects NaN, infinity and magnitudes above ~1e19 (whose squares overflow).
            bad |= nx * nx + ny * ny + b * b < kInfinity ? 0u : 1u;
        }
        return bad == 0u;
    }
    [[nodiscard]] float nx(int i) const { return rows_[i].normal.x(); }
    [[nodiscard]] float ny(int i) const { return rows_[i].normal.y(); }
    [[nodiscard]] float offset(int i) const { return rows_[i].offset; }
    [[nodiscard]] float norm2(int i) const {
        return rows_[i].normal.x() * rows_[i].normal.x() + rows_[i].normal.y() * rows_[i].normal.y();
    }

    /// The first row j >= from, not in `skip`, that (x, y) violates (slack < 0), else count.
    [[nodiscard]] int firstViolated(int from, float x, float y, std::uint32_t skip) const {
        for (int j = from; j < count_; ++j) {
            if (!(slack(j, x, y) >= 0.0f) && ((skip >> static_cast<unsigned>(j)) & 1u) == 0u) {
                return j;
            }
        }
        return count_;
    }

    /// The row (x, y) violates most (least slack, the lowest index on ties), or -1 if none.
    [[nodiscard]] int mostViolated(float x, float y) const {
        float least = 0.0f;
        int at = -1;
        for (int j = 0; j < count_; ++j) {
            const float sj = slack(j, x, y);
            at = sj < least ? j : at;
            least = sj < least ? sj : least;
        }
        return at;
    }

    /// Narrows `range` by the rows whose bit is set in `active`. False when an active row
    /// parallel to the line excludes all of it. Only the (rare, well-predicted) parallel case
    /// branches: on random instances the bound updates are coin flips, so they are selects, and a
    /// row that cannot bound an end contributes NaN to it, which the compare-select ignores.
    [[gnu::always_inline]] bool narrow(std::uint32_t active, const Line& line, Interval& range) const {
        constexpr float kIgnore[2] = {NAN, 1.0f};
        const int end = active == 0u ? 0 : 32 - __builtin_clz(active);
        bool feasible = true;
        float lo = range.lo;
        float hi = range.hi;
        int loBy = range.loBy;
        int hiBy = range.hiBy;
        for (int j = 0; j < end; ++j) {
            const unsigned on = (active >> static_cast<unsigned>(j)) & 1u;
            // Row j on the line: (n_j . d) t >= b_j - n_j . p0.
            const float njx = rows_[j].normal.x();
            const float njy = rows_[j].normal.y();
            const float nd = njx * line.dx + njy * line.dy;
            const float gap = rows_[j].offset - (njx * line.p0x + njy * line.p0y);
            const float nj2 = njx * njx + njy * njy;
            if (nj2 <= line.zero2) {
                continue;  // a zero row constrains no line (one the point violates is dropped when reached)
            }
            if (nd * nd <= line.parallelScale * nj2) {
                if (on != 0u && parallelRowExcludes(gap, line.feasibility2, nj2)) {
                    feasible = false;
                }
                continue;
            }
            const float t = gap / nd;
            const unsigned lower = nd > 0.0f ? 1u : 0u;
            const float loCandidate = t * kIgnore[on & lower];
            const float hiCandidate = t * kIgnore[on & (lower ^ 1u)];
            loBy = loCandidate > lo ? j : loBy;
            lo = loCandidate > lo ? loCandidate : lo;
            hiBy = hiCandidate < hi ? j : hiBy;
            hi = hiCandidate < hi ? hiCandidate : hi;
        }
        range = Interval{lo, hi, loBy, hiBy};
        return feasible;
    }

private:
    [[nodiscard]] float slack(int j, float x, float y) const {
        return rows_[j].normal.x() * x + rows_[j].normal.y() * y - rows_[j].offset;
    }

    const HalfPlane* rows_ = nullptr;
    int count_ = 0;
};

#if EARSHOT_QP_HAVE_SSE
inline constexpr float kZeroRow[3] = {0.0f, 0.0f, 0.0f};

class SseRows {
public:
    /// Transposes the rows into four-wide columns (zero rows pad the last block, which no
    /// check violates and no scan activates) and notes the zero rows (|n|^2 <= zero2); false if
    /// any row is non-finite or too large.
    bool prepare(const HalfPlane* rows, int count, float zero2) {
        static_assert(sizeof(HalfPlane) == 3 * sizeof(float), "rows are packed (nx, ny, b) triples");
        count_ = count;
        blocks_ = (count + 3) / 4;
        const float* p = &rows[0].normal.x();
        __m128 bad = _mm_setzero_ps();
        const __m128 limit = _mm_set1_ps(kInfinity);
        const __m128 zeroLimit = _mm_set1_ps(zero2);
        std::uint32_t zero = 0;
        for (int k = 0; k < blocks_; ++k) {
            const int first = 4 * k;
            __m128 x;
            __m128 y;
            __m128 b;
            if (first + 4 <= count) {
                // [x0 y0 b0 x1] [y1 b1 x2 y2] [b2 x3 y3 b3] -> columns
                const float* block = p + static_cast<std::ptrdiff_t>(3) * first;
                const __m128 a = _mm_loadu_ps(block);
                const __m128 c = _mm_loadu_ps(block + 4);
                const __m128 e = _mm_loadu_ps(block + 8);
                const __m128 x23 = _mm_shuffle_ps(c, e, _MM_SHUFFLE(1, 1, 2, 2));  // [x2 x2 x3 x3]
                const __m128 y23 = _mm_shuffle_ps(c, e, _MM_SHUFFLE(2, 2, 3, 3));  // [y2 y2 y3 y3]
                const __m128 b01 = _mm_shuffle_ps(a, c, _MM_SHUFFLE(1, 1, 2, 2));  // [b0 b0 b1 b1]
                x = _mm_shuffle_ps(a, x23, _MM_SHUFFLE(2, 0, 3, 0));
                y = _mm_shuffle_ps(_mm_shuffle_ps(a, c, _MM_SHUFFLE(0, 0, 1, 1)), y23, _MM_SHUFFLE(2, 0, 2, 0));
                b = _mm_shuffle_ps(b01, e, _MM_SHUFFLE(3, 0, 2, 0));
            } else {
                // The last, partial block: lanes past the end read a zero row (in registers, not
                // through a stack buffer, whose scalar stores a vector load would stall on).
                const int rem = count - first;
                const float* r0 = p + static_cast<std::ptrdiff_t>(3) * first;
                const float* r1 = rem > 1 ? r0 + 3 : kZeroRow;
                const float* r2 = rem > 2 ? r0 + 6 : kZeroRow;
                x = _mm_setr_ps(r0[0], r1[0], r2[0], 0.0f);
                y = _mm_setr_ps(r0[1], r1[1], r2[1], 0.0f);
                b = _mm_setr_ps(r0[2], r1[2], r2[2], 0.0f);
            }
            const __m128 n2 = _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
            bad = _mm_or_ps(bad, _mm_cmpnlt_ps(_mm_add_ps(n2, _mm_mul_ps(b, b)), limit));
            zero |= static_cast<std::uint32_t>(_mm_movemask_ps(_mm_cmple_ps(n2, zeroLimit))) << static_cast<unsigned>(first);
            _mm_store_ps(x_ + first, x);
            _mm_store_ps(y_ + first, y);
            _mm_store_ps(b_ + first, b);
            _mm_store_ps(n2_ + first, n2);
        }
        // Padding lanes are zero rows too; keep only real ones.
        zeroRows_ = count == 32 ? zero : zero & ((1u << static_cast<unsigned>(count)) - 1u);
        return _mm_movemask_ps(bad) == 0;
    }
    [[nodiscard]] float nx(int i) const { return x_[i]; }
    [[nodiscard]] float ny(int i) const { return y_[i]; }
    [[nodiscard]] float offset(int i) const { return b_[i]; }
    [[nodiscard]] float norm2(int i) const { return n2_[i]; }

    [[nodiscard]] int firstViolated(int from, float x, float y, std::uint32_t skip) const {
        const __m128 px = _mm_set1_ps(x);
        const __m128 py = _mm_set1_ps(y);
        unsigned keep = 0xFu << static_cast<unsigned>(from % 4);  // lanes at or after `from`
        for (int k = from / 4; k < blocks_; ++k) {
            const int first = 4 * k;
            const unsigned violated =
                static_cast<unsigned>(_mm_movemask_ps(_mm_cmpnge_ps(slack(first, px, py), _mm_setzero_ps()))) &
                keep & ~(skip >> static_cast<unsigned>(first));
            if (violated != 0u) {
                return first + __builtin_ctz(violated);
            }
            keep = 0xFu;
        }
        return count_;
    }

    [[nodiscard]] int mostViolated(float x, float y) const {
        const __m128 px = _mm_set1_ps(x);
        const __m128 py = _mm_set1_ps(y);
        __m128 least = _mm_setzero_ps();
        __m128 at = _mm_set1_ps(-1.0f);
        __m128 index = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f);
        for (int k = 0; k < blocks_; ++k) {
            const __m128 sj = slack(4 * k, px, py);
            const __m128 lower = _mm_cmplt_ps(sj, least);
            least = select(lower, sj, least);
            at = select(lower, index, at);
            index = _mm_add_ps(index, _mm_set1_ps(4.0f));
        }
        const __m128 lowest = allLanes<false>(least);
        const __m128 first = lowestIndex(select(_mm_cmpeq_ps(least, lowest), at, _mm_set1_ps(1e9f)));
        return _mm_cvtss_f32(lowest) < 0.0f ? _mm_cvttss_si32(first) : -1;
    }

    bool narrow(std::uint32_t allActive, const Line& line, Interval& range) const {
        const std::uint32_t active = allActive & ~zeroRows_;  // a zero row constrains no line (noted in prepare)
        const __m128 dx = _mm_set1_ps(line.dx);
        const __m128 dy = _mm_set1_ps(line.dy);
        const __m128 px = _mm_set1_ps(line.p0x);
        const __m128 py = _mm_set1_ps(line.p0y);
        const __m128 par = _mm_set1_ps(line.parallelScale);
        const __m128 feas2 = _mm_set1_ps(line.feasibility2);
        const __m128 zero = _mm_setzero_ps();
        const __m128i laneBits = _mm_setr_epi32(1, 2, 4, 8);
        __m128 lo = _mm_set1_ps(-INFINITY);
        __m128 hi = _mm_set1_ps(INFINITY);
        __m128 loIndex = _mm_set1_ps(-1.0f);
        __m128 hiIndex = _mm_set1_ps(-1.0f);
        __m128 index = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f);
        __m128 excluded = zero;
        if (active == 0u) {
            return true;  // the first row taken: only the box narrows its line
        }
        // Every block, not just those holding active rows: a trip count that varies from move
        // to move would cost a mispredicted exit each time.
        for (int k = 0; k < blocks_; ++k) {
            const int first = 4 * k;
            const __m128i bits = _mm_set1_epi32(static_cast<int>((active >> static_cast<unsigned>(first)) & 0xFu));
            const __m128 on = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(bits, laneBits), laneBits));
            const __m128 nx = _mm_load_ps(x_ + first);
            const __m128 ny = _mm_load_ps(y_ + first);
            const __m128 n2 = _mm_load_ps(n2_ + first);
            const __m128 nd = _mm_add_ps(_mm_mul_ps(nx, dx), _mm_mul_ps(ny, dy));
            const __m128 gap =
                _mm_sub_ps(_mm_load_ps(b_ + first), _mm_add_ps(_mm_mul_ps(nx, px), _mm_mul_ps(ny, py)));
            const __m128 parallel = _mm_cmple_ps(_mm_mul_ps(nd, nd), _mm_mul_ps(par, n2));
            const __m128 excludes = _mm_and_ps(_mm_cmpgt_ps(gap, zero),
                                               _mm_cmpgt_ps(_mm_mul_ps(gap, gap), _mm_mul_ps(feas2, n2)));
            excluded = _mm_or_ps(excluded, _mm_and_ps(_mm_and_ps(on, parallel), excludes));
            const __m128 t = _mm_div_ps(gap, nd);  // lanes it is not meaningful in are masked below
            const __m128 bounding = _mm_andnot_ps(parallel, on);
            const __m128 rising = _mm_cmpgt_ps(nd, zero);
            const __m128 raiseLo = _mm_and_ps(_mm_and_ps(bounding, rising), _mm_cmpgt_ps(t, lo));
            const __m128 dropHi = _mm_and_ps(_mm_andnot_ps(rising, bounding), _mm_cmplt_ps(t, hi));
            lo = select(raiseLo, t, lo);
            loIndex = select(raiseLo, index, loIndex);
            hi = select(dropHi, t, hi);
            hiIndex = select(dropHi, index, hiIndex);
            index = _mm_add_ps(index, _mm_set1_ps(4.0f));
        }
        // Across lanes: the best value, the lowest row index on ties (as the sequential scan).
        // Lane values are never NaN (only compared-greater candidates enter), so max/min are exact.
        const __m128 loMax = allLanes<true>(lo);
        const __m128 hiMin = allLanes<false>(hi);
        const __m128 none = _mm_set1_ps(1e9f);
        const __m128 loAt = lowestIndex(select(_mm_cmpeq_ps(lo, loMax), loIndex, none));
        const __m128 hiAt = lowestIndex(select(_mm_cmpeq_ps(hi, hiMin), hiIndex, none));
        // A row replaces the box's bound only if strictly tighter (the box comes first).
        const float rowLo = _mm_cvtss_f32(loMax);
        const float rowHi = _mm_cvtss_f32(hiMin);
        const bool rowSetsLo = rowLo > range.lo;
        const bool rowSetsHi = rowHi < range.hi;
        range.loBy = rowSetsLo ? _mm_cvttss_si32(loAt) : range.loBy;
        range.lo = rowSetsLo ? rowLo : range.lo;
        range.hiBy = rowSetsHi ? _mm_cvttss_si32(hiAt) : range.hiBy;
        range.hi = rowSetsHi ? rowHi : range.hi;
        return _mm_movemask_ps(excluded) == 0;
    }

private:
    [[nodiscard]] __m128 slack(int first, __m128 px, __m128 py) const {
        return _mm_sub_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(x_ + first), px), _mm_mul_ps(_mm_load_ps(y_ + first), py)),
                          _mm_load_ps(b_ + first));
    }

    /// Every lane set to the maximum (kMax) or minimum of v's lanes.
    template <bool kMax>
    [[nodiscard]] static __m128 allLanes(__m128 v) {
        const __m128 pairs = kMax ? _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)))
                                  : _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
        return kMax ? _mm_max_ps(pairs, _mm_shuffle_ps(pairs, pairs, _MM_SHUFFLE(1, 0, 3, 2)))
                    : _mm_min_ps(pairs, _mm_shuffle_ps(pairs, pairs, _MM_SHUFFLE(1, 0, 3, 2)));
    }
    [[nodiscard]] static __m128 lowestIndex(__m128 indices) { return allLanes<false>(indices); }
    [[nodiscard]] static __m128 select(__m128 mask, __m128 a, __m128 b) {
        return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
    }

    int count_ = 0;
    int blocks_ = 0;
    std::uint32_t zeroRows_ = 0;
    alignas(16) float x_[kMaxSupportedRows];
    alignas(16) float y_[kMaxSupportedRows];
    alignas(16) float b_[kMaxSupportedRows];
    alignas(16) float n2_[kMaxSupportedRows];
};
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
[[gnu::always_inline]] inline void takeRow(const Rows& kernel, const Scaled& d, const Tolerances& tol, int i, std::uint32_t before,
             PassState& st) {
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
    const Line line{nx * scale, ny * scale, -ny, nx, tol.parallel * tol.parallel * n2,
                    tol.feasibility * tol.feasibility, tol.zeroNorm * tol.zeroNorm};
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
[[gnu::always_inline]] inline PassState runPass(const Rows& kernel, const Scaled& d, const Tolerances& tol, int m, int lead,
                                                float boxX, float boxY) {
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
                                        problem.upper.x() * sx, problem.lower.y() * sy, problem.upper.y() * sy}
                               : Scaled{problem.target.x(), problem.target.y(), problem.lower.x(),
                                        problem.upper.x(), problem.lower.y(), problem.upper.y()};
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
                       (problem.capacity <= kMaxSupportedRows) & (problem.rows != nullptr) & (wx > 0.0f) &
                       (wy > 0.0f) & (lx <= ux) & (ly <= uy);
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
