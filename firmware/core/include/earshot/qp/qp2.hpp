// SPDX-License-Identifier: MIT
#pragma once
// The exact 2-variable safety QP:
//   minimize (u - target)^T W (u - target), W = diag(weight) > 0
//   subject to lower <= u <= upper and normal_i . u >= offset_i, i < count <= kMaxHalfPlanes.
// Solved by an incremental (Seidel-style) method over the half-planes in the given order:
// expected O(m), worst case O(m^2), no iteration limits, no allocation. See docs/qp.md.
#include <array>
#include <cstdint>

#include "earshot/math/types.hpp"

#ifndef EARSHOT_QP_CAPACITY
#define EARSHOT_QP_CAPACITY 16
#endif

namespace earshot::qp {

/// Default capacity of a Problem (16); BasicProblem<N> allows up to 32.
inline constexpr int kMaxHalfPlanes = EARSHOT_QP_CAPACITY;
inline constexpr int kMaxSupportedRows = 32;  ///< the dropped-row mask is 32 bits
static_assert(kMaxHalfPlanes > 0 && kMaxHalfPlanes <= kMaxSupportedRows, "dropped-row mask is 32 bits");

/// Tolerances, all in units of u after row normalisation (distance in the weighted space).
struct Tolerances {
    /// A row is satisfied when normal . u >= offset - feasibility * |normal|.
    float feasibility = 1e-5f;
    /// Rows with |normal| below this are zero rows: satisfied iff offset <= feasibility.
    float zeroNorm = 1e-9f;
    /// Two rows are parallel when |sin(angle between them)| is below this.
    float parallel = 1e-6f;
};

struct HalfPlane {
    Vec2f normal = Vec2f::Zero();
    float offset = 0.0f;
};

template <int Capacity>
struct BasicProblem {
    static_assert(Capacity > 0 && Capacity <= kMaxSupportedRows, "at most 32 rows");
    Vec2f target = Vec2f::Zero();  ///< u_nom
    Vec2f weight = Vec2f::Ones();  ///< diagonal of W, each > 0
    Vec2f lower = Vec2f::Constant(-1.0f);
    Vec2f upper = Vec2f::Constant(1.0f);
    /// Rows and their count as plain data, not a Vector: the solver takes any capacity through a
    /// ProblemView and treats the count as untrusted input (outside [0, capacity]: InvalidInput).
    std::array<HalfPlane, Capacity> rows{};
    int count = 0;  ///< rows in use, 0..Capacity
};

using Problem = BasicProblem<kMaxHalfPlanes>;

/// What the solver reads: a problem of any capacity, without copying its rows.
struct ProblemView {
    Vec2f target;
    Vec2f weight;
    Vec2f lower;
    Vec2f upper;
    const HalfPlane* rows;
    int count;
    int capacity;
};

template <int Capacity>
[[nodiscard]] ProblemView viewOf(const BasicProblem<Capacity>& p) {
    return ProblemView{p.target, p.weight, p.lower, p.upper, p.rows.data(), p.count, Capacity};
}

enum class Status : std::uint8_t {
    Optimal,       ///< u is the exact optimum (within tolerances)
    Infeasible,    ///< no u meets every row; u is the documented fallback (see below)
    InvalidInput,  ///< non-finite or huge (> 1e19) data, bad weights, lower > upper or bad count; u is the fallback
};

/// Result of a solve.
///  - Optimal: u minimises the cost over the box and all rows.
///  - Infeasible: rows are taken in the given order (put the most important first); each row
///    that cannot hold together with the box and the rows already kept is dropped and flagged in
///    droppedMask. u is then the exact optimum over the box and the kept rows. Deterministic.
///  - InvalidInput: u = target clamped to the box if both are finite, else the box point nearest 0.
struct Result {
    Status status = Status::Optimal;
    Vec2f u = Vec2f::Zero();
    std::uint32_t droppedMask = 0;  ///< bit i set: row i was dropped (Infeasible only)
    int dropped = 0;
};

[[nodiscard]] Result solve(const ProblemView& problem, const Tolerances& tolerances = Tolerances{});

template <int Capacity>
[[nodiscard]] Result solve(const BasicProblem<Capacity>& problem, const Tolerances& tolerances = Tolerances{}) {
    return solve(viewOf(problem), tolerances);
}

namespace detail {
/// The two row kernels behind solve(), for tests. solvePortable scans one row at a time, as the
/// MCU does; solveWide scans four rows per step with SSE2 on x86-64 hosts (elsewhere it is the
/// portable kernel). Their arithmetic is the same, lane for lane: the core_qp tests hold them
/// bit-identical, which keeps the SIL host and the MCU bit-exact. solve() picks by row count.
[[nodiscard]] Result solvePortable(const ProblemView& problem, const Tolerances& tolerances = Tolerances{});
[[nodiscard]] Result solveWide(const ProblemView& problem, const Tolerances& tolerances = Tolerances{});
}  // namespace detail

}  // namespace earshot::qp
