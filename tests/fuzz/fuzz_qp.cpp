// SPDX-License-Identifier: MIT
// libFuzzer target: the QP with arbitrary floats. Properties: never crashes, never reports an
// unknown status, the output is always finite, inside the box whenever the box is valid, and an
// Optimal answer on sane data satisfies every row.
#include <cmath>

#include "earshot/qp/qp2.hpp"
#include "fuzz_input.hpp"

using earshot::Vec2f;
namespace qp = earshot::qp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Bytes in(data, size);
    qp::BasicProblem<32> p;
    p.count = static_cast<int>(in.take<std::uint8_t>() % 40) - 2;  // also out of range
    p.target = Vec2f(in.take<float>(), in.take<float>());
    const std::uint8_t flags = in.take<std::uint8_t>();
    if (flags & 1u) p.weight = Vec2f(in.take<float>(), in.take<float>());
    p.lower = Vec2f(in.take<float>(), in.take<float>());
    p.upper = Vec2f(in.take<float>(), in.take<float>());
    for (auto& r : p.rows) {
        r.normal = Vec2f(in.take<float>(), in.take<float>());
        r.offset = in.take<float>();
    }
    const qp::Result r = qp::solve(p);
    fuzz::require(r.status == qp::Status::Optimal || r.status == qp::Status::Infeasible ||
                  r.status == qp::Status::InvalidInput);
    fuzz::require(std::isfinite(r.u.x()) && std::isfinite(r.u.y()));
    const bool boxOk = std::isfinite(p.lower.x()) && std::isfinite(p.lower.y()) && std::isfinite(p.upper.x()) &&
                       std::isfinite(p.upper.y()) && p.lower.x() <= p.upper.x() && p.lower.y() <= p.upper.y();
    if (boxOk) {
        fuzz::require(r.u.x() >= p.lower.x() && r.u.x() <= p.upper.x());
        fuzz::require(r.u.y() >= p.lower.y() && r.u.y() <= p.upper.y());
    }
    if (r.status == qp::Status::Optimal) {
        // Sane data only: the tolerance is absolute after normalisation, so it is meaningful when
        // magnitudes are moderate.
        bool sane = p.count >= 0 && std::fabs(p.upper.x() - p.lower.x()) < 1e3f &&
                    std::fabs(p.upper.y() - p.lower.y()) < 1e3f && std::fabs(p.lower.x()) < 1e3f &&
                    std::fabs(p.lower.y()) < 1e3f && p.weight == Vec2f::Ones();
        for (int i = 0; sane && i < p.count; ++i) {
            const auto& row = p.rows[static_cast<unsigned>(i)];
            const float n = row.normal.norm();
            sane = n > 1e-3f && n < 1e3f && std::fabs(row.offset) < 1e3f;
        }
        for (int i = 0; sane && i < p.count; ++i) {
            const auto& row = p.rows[static_cast<unsigned>(i)];
            const float slack = (row.normal.dot(r.u) - row.offset) / row.normal.norm();
            fuzz::require(slack >= -1e-3f);
        }
    }
    return 0;
}
