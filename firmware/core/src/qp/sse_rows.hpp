// SPDX-License-Identifier: MIT
#pragma once
// The four-rows-per-step SSE2 row kernel (see row_kernel.hpp), on x86-64 hosts unless
// EARSHOT_QP_PORTABLE_ONLY is defined. EARSHOT_QP_HAVE_SSE says whether it is there.
#if defined(__SSE2__) && !defined(EARSHOT_QP_PORTABLE_ONLY)
#include <emmintrin.h>
#define EARSHOT_QP_HAVE_SSE 1
#else
#define EARSHOT_QP_HAVE_SSE 0
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "earshot/qp/qp2.hpp"
#include "row_kernel.hpp"

#if EARSHOT_QP_HAVE_SSE
namespace earshot::qp {
namespace {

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
            zero |= static_cast<std::uint32_t>(_mm_movemask_ps(_mm_cmple_ps(n2, zeroLimit)))
                    << static_cast<unsigned>(first);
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
                static_cast<unsigned>(_mm_movemask_ps(_mm_cmpnge_ps(slack(first, px, py), _mm_setzero_ps()))) & keep &
                ~(skip >> static_cast<unsigned>(first));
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
            const __m128 gap = _mm_sub_ps(_mm_load_ps(b_ + first), _mm_add_ps(_mm_mul_ps(nx, px), _mm_mul_ps(ny, py)));
            const __m128 parallel = _mm_cmple_ps(_mm_mul_ps(nd, nd), _mm_mul_ps(par, n2));
            const __m128 excludes =
                _mm_and_ps(_mm_cmpgt_ps(gap, zero), _mm_cmpgt_ps(_mm_mul_ps(gap, gap), _mm_mul_ps(feas2, n2)));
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

}  // namespace
}  // namespace earshot::qp
#endif
