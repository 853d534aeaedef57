// SPDX-License-Identifier: MIT
#pragma once
// The relaxation chain's first level (FilterParams::relax, docs/safety.md): when the QP at the
// full inflated sizes is infeasible, keep the physical sizes and the input box hard and enforce
// the largest feasible fraction of the inflation instead.
#include "earshot/qp/qp2.hpp"
#include "earshot/safety/barrier_rows.hpp"

namespace earshot::safety {

/// Bisection steps for the largest feasible inflation scale: 1/64 of the margin.
inline constexpr int kInflationBisections = 6;

/// Called after the full-size QP was infeasible. If the physical sizes alone are feasible, finds
/// the largest feasible inflation scale (kInflationBisections steps), leaves out's reports and
/// `problem` at that scale, sets out.relaxation = InflationScaled and returns that solution.
/// Otherwise returns the physical-size result (infeasible: rows dropped, relaxation level 2),
/// with out's reports at the physical sizes. Bounded: at most 1 + kInflationBisections solves and
/// 2 + kInflationBisections assemblies (the last only when the last bisection step was infeasible).
[[nodiscard]] qp::Result relaxInflation(const FilterParams& params, const World& world, const FilterInputs& in,
                                        FilterOutputs& out, RowProblem& problem, RowOrder& order, DirectionMemo& memo,
                                        BarrierMeasures& measures);

}  // namespace earshot::safety
