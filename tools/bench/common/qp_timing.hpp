// SPDX-License-Identifier: MIT
#pragma once
// One measurement of qp::solve over distinct instances, as qp_bench and loop_bench both take it.
#include <vector>

#include "bench_clock.hpp"
#include "earshot/qp/qp2.hpp"

namespace bench {

struct QpSweep {
    std::vector<double> ns;  ///< every timed solve, in order
    int optimal = 0;         ///< timed solves that returned Optimal
    double untimedNs = 0.0;  ///< one sweep over all instances without per-call timers
};

/// A warm-up pass (caches, the branch predictor on the code, not on one instance), `passes`
/// passes with each solve timed alone (the timer overhead subtracted), then one untimed sweep.
/// `sink` keeps the solves from being optimised away.
inline QpSweep timeQpSolves(const std::vector<earshot::qp::Problem>& problems, int passes, const TscTimer& timer,
                            volatile float& sink) {
    namespace qp = earshot::qp;
    QpSweep out;
    for (const auto& p : problems) sink = sink + qp::solve(p).u.x();
    out.ns.reserve(problems.size() * static_cast<std::size_t>(passes));
    for (int pass = 0; pass < passes; ++pass) {
        for (const auto& p : problems) {
            const auto t0 = ticksBegin();
            const qp::Result r = qp::solve(p);
            const auto t1 = ticksEnd();
            sink = sink + r.u.x();
            out.optimal += r.status == qp::Status::Optimal ? 1 : 0;
            out.ns.push_back(timer.ns(t0, t1));
        }
    }
    const auto b0 = ticksBegin();
    for (const auto& p : problems) sink = sink + qp::solve(p).u.y();
    const auto b1 = ticksEnd();
    out.untimedNs = timer.spanNs(b0, b1);
    return out;
}

}  // namespace bench
