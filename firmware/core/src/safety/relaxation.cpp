// SPDX-License-Identifier: MIT
#include "earshot/safety/relaxation.hpp"

namespace earshot::safety {

qp::Result relaxInflation(const FilterParams& params, const World& world, const FilterInputs& in, FilterOutputs& out,
                          RowProblem& problem, RowOrder& order, DirectionMemo& memo, BarrierMeasures& measures) {
    // The physical sizes (and input bounds) stay hard; the inflated margin gives way, as little
    // as possible: the largest feasible fraction of it.
    assembleBarrierRows(params, world, in, 0.0f, out, problem, order, memo, measures);
    qp::Result physical = qp::solve(problem, params.tolerances);
    if (physical.status != qp::Status::Optimal) {
        return physical;  // level 2: even the physical sizes conflict; drop the least critical
    }
    float feasibleScale = 0.0f;
    float infeasibleScale = 1.0f;
    qp::Result best = physical;
    bool lastFeasible = true;  // the reports and rows are at the scale last assembled
    for (int k = 0; k < kInflationBisections; ++k) {
        const float mid = 0.5f * (feasibleScale + infeasibleScale);
        assembleBarrierRows(params, world, in, mid, out, problem, order, memo, measures);
        const qp::Result trial = qp::solve(problem, params.tolerances);
        lastFeasible = trial.status == qp::Status::Optimal;
        if (lastFeasible) {
            feasibleScale = mid;
            best = trial;
        } else {
            infeasibleScale = mid;
        }
    }
    if (!lastFeasible) {
        // Reports match the enforced sizes (when the last trial was feasible they already do).
        assembleBarrierRows(params, world, in, feasibleScale, out, problem, order, memo, measures);
    }
    out.relaxation = Relaxation::InflationScaled;
    return best;
}

}  // namespace earshot::safety
