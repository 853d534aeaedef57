// SPDX-License-Identifier: MIT
#pragma once
// The row-at-a-time row kernel (see row_kernel.hpp): the MCU's, and the host's below 8 rows.
#include <cmath>
#include <cstdint>

#include "earshot/qp/qp2.hpp"
#include "row_kernel.hpp"

namespace earshot::qp {
namespace {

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

}  // namespace
}  // namespace earshot::qp
