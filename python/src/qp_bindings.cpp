// SPDX-License-Identifier: MIT
// earshot.qp.solve: the product's exact 2-variable QP (qp::solve) over up to 32 rows.
#include "bindings.hpp"
#include "earshot/qp/qp2.hpp"

namespace earshot_py {

namespace qp = earshot::qp;

const char* qpStatusName(qp::Status s) {
    switch (s) {
        case qp::Status::Optimal: return "optimal";
        case qp::Status::Infeasible: return "infeasible";
        case qp::Status::InvalidInput: return "invalid_input";
    }
    return "unknown";
}

namespace {

struct SolveResult {
    qp::Result result;
};

}  // namespace

void bindQp(py::module_& m) {
    py::module_ sub = m.def_submodule("qp", "The exact 2-variable safety QP (docs/qp.md)");
    py::class_<SolveResult>(sub, "Result", "What qp.solve returned (qp::Result).")
        .def_property_readonly(
            "u",
            [](const SolveResult& r) {
                py::array_t<double> a(2);
                a.mutable_data()[0] = static_cast<double>(r.result.u.x());
                a.mutable_data()[1] = static_cast<double>(r.result.u.y());
                return a;
            },
            "the solution [u0, u1] (float64 copy of the float32 result)")
        .def_property_readonly(
            "status", [](const SolveResult& r) { return qpStatusName(r.result.status); },
            "'optimal', 'infeasible' (rows dropped, see dropped_mask) or 'invalid_input'")
        .def_property_readonly(
            "dropped_mask", [](const SolveResult& r) { return r.result.droppedMask; }, "bit i: row i dropped")
        .def_property_readonly("dropped", [](const SolveResult& r) { return r.result.dropped; })
        .def("__repr__", [](const SolveResult& r) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "Result(u=[%.9g, %.9g], status='%s', dropped_mask=%#x)",
                          static_cast<double>(r.result.u.x()), static_cast<double>(r.result.u.y()),
                          qpStatusName(r.result.status), r.result.droppedMask);
            return std::string(buf);
        });
    sub.def(
        "solve",
        [](py::handle target, py::handle weight, py::handle lower, py::handle upper, py::handle normals,
           py::handle offsets, py::handle feasibility, py::handle zeroNorm, py::handle parallel) {
            qp::BasicProblem<qp::kMaxSupportedRows> p;
            const FloatMatrix t(target, "target", 2);
            p.target = earshot::Vec2f(t.at(0), t.at(1));
            if (!weight.is_none()) {
                const FloatMatrix w(weight, "weight", 2);
                p.weight = earshot::Vec2f(w.at(0), w.at(1));
            }
            if (!lower.is_none()) {
                const FloatMatrix l(lower, "lower", 2);
                p.lower = earshot::Vec2f(l.at(0), l.at(1));
            }
            if (!upper.is_none()) {
                const FloatMatrix u(upper, "upper", 2);
                p.upper = earshot::Vec2f(u.at(0), u.at(1));
            }
            const FloatMatrix n(normals, "normals", 2, 2, qp::kMaxSupportedRows);
            int rows = 0;
            if (offsets.is_none()) {
                if (n.rows() > 0) raiseValue("offsets must be given with normals");
            } else {
                py::array flat = realArray(offsets, "offsets");
                if (flat.ndim() != 1) raiseValue("offsets must be a numeric array of shape (m,)");
                rows = static_cast<int>(flat.size());
                if (rows != n.rows()) {
                    raiseValue("offsets has " + std::to_string(rows) + " values for " + std::to_string(n.rows()) +
                               " normals");
                }
                const FloatMatrix o(flat.reshape({static_cast<py::ssize_t>(rows), py::ssize_t{1}}), "offsets", 1, 1,
                                    qp::kMaxSupportedRows);
                for (int i = 0; i < rows; ++i) {
                    p.rows[static_cast<std::size_t>(i)].normal = earshot::Vec2f(n.at(i, 0), n.at(i, 1));
                    p.rows[static_cast<std::size_t>(i)].offset = o.at(i, 0);
                }
            }
            p.count = rows;
            qp::Tolerances tol;
            if (!feasibility.is_none()) tol.feasibility = finiteFloat(feasibility, "feasibility");
            if (!zeroNorm.is_none()) tol.zeroNorm = finiteFloat(zeroNorm, "zero_norm");
            if (!parallel.is_none()) tol.parallel = finiteFloat(parallel, "parallel");
            return SolveResult{qp::solve(p, tol)};
        },
        py::arg("target"), py::arg("weight") = py::none(), py::arg("lower") = py::none(), py::arg("upper") = py::none(),
        py::arg("normals") = py::none(), py::arg("offsets") = py::none(), py::kw_only(),
        py::arg("feasibility") = py::none(), py::arg("zero_norm") = py::none(), py::arg("parallel") = py::none(),
        "solve(target, weight=(1, 1), lower=(-1, -1), upper=(1, 1), normals=None, offsets=None) -> Result: "
        "minimise (u - target)^T diag(weight) (u - target) over lower <= u <= upper and normals[i] . u >= "
        "offsets[i] (at most 32 rows), with the product's solver.");
    sub.attr("MAX_ROWS") = qp::kMaxSupportedRows;
}

}  // namespace earshot_py
