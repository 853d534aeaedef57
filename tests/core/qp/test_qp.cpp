// SPDX-License-Identifier: MIT
// The QP solver against the brute-force double-precision oracle, plus degenerate cases.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <random>

#include "earshot/qp/qp2.hpp"
#include "qp_oracle.hpp"

using earshot::Vec2f;
namespace qp = earshot::qp;

namespace {

constexpr int kInstancesPerM = 100000;
constexpr double kAgreeTol = 1e-4;     // |du| against the oracle
constexpr double kVerdictBand = 1e-4;  // verdicts may differ only if b +- this flips feasibility

oracle::Qp toOracle(const qp::Problem& p, double shift) {
    // shift > 0 tightens every row and shrinks the box by `shift` (distance units); < 0 relaxes.
    oracle::Qp q;
    q.tx = p.target.x();
    q.ty = p.target.y();
    q.wx = p.weight.x();
    q.wy = p.weight.y();
    q.lox = double(p.lower.x()) + shift;
    q.hix = double(p.upper.x()) - shift;
    q.loy = double(p.lower.y()) + shift;
    q.hiy = double(p.upper.y()) - shift;
    if (q.lox > q.hix) q.lox = q.hix = 0.5 * (q.lox + q.hix);
    if (q.loy > q.hiy) q.loy = q.hiy = 0.5 * (q.loy + q.hiy);
    for (int i = 0; i < p.count; ++i) {
        const auto& r = p.rows[static_cast<unsigned>(i)];
        const double n = std::hypot(double(r.normal.x()), double(r.normal.y()));
        q.rows.push_back({r.normal.x() / n, r.normal.y() / n, r.offset / n + shift});
    }
    return q;
}

struct Generator {
    std::mt19937_64 rng;
    explicit Generator(std::uint64_t seed) : rng(seed) {}
    double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

    // Instances feasible by construction (rows through a point inside the box), or random offsets (often infeasible),
    // with random row scales and, sometimes, random diagonal weights.
    qp::Problem make(int m, bool feasibleByConstruction, bool weighted) {
        qp::Problem p;
        p.lower = Vec2f(-2.5f, -1.0f);
        p.upper = Vec2f(2.5f, 1.0f);
        p.target = Vec2f(float(uni(-3.0, 3.0)), float(uni(-1.2, 1.2)));
        if (weighted) p.weight = Vec2f(float(std::pow(10.0, uni(-1, 1))), float(std::pow(10.0, uni(-1, 1))));
        const double px = uni(-2.0, 2.0), py = uni(-0.8, 0.8);
        p.count = m;
        for (int i = 0; i < m; ++i) {
            const double ang = uni(-M_PI, M_PI);
            const double gx = std::cos(ang), gy = std::sin(ang);
            double b;
            if (feasibleByConstruction) {
                b = std::min(gx * px + gy * py - 0.05, gx * p.target.x() + gy * p.target.y() + uni(-1, 1));
            } else {
                const double qx = uni(-2.5, 2.5), qy = uni(-1, 1);
                b = gx * qx + gy * qy + uni(-0.3, 0.6);
            }
            const double scale = std::pow(10.0, uni(-2, 1));
            p.rows[static_cast<unsigned>(i)] = {Vec2f(float(gx * scale), float(gy * scale)), float(b * scale)};
        }
        return p;
    }
};

struct Tally {
    long optimal = 0, infeasible = 0, bandAmbiguous = 0;
    double maxDu = 0, maxKkt = 0, maxViolation = 0;
};

void checkInstance(const qp::Problem& p, Tally& t) {
    const qp::Result r = qp::solve(p);
    REQUIRE(r.status != qp::Status::InvalidInput);
    const oracle::Qp exact = toOracle(p, 0.0);
    const bool tightFeasible = oracle::solve(toOracle(p, kVerdictBand)).feasible;
    const bool looseFeasible = oracle::solve(toOracle(p, -kVerdictBand)).feasible;
    if (tightFeasible) REQUIRE(r.status == qp::Status::Optimal);
    if (!looseFeasible) REQUIRE(r.status == qp::Status::Infeasible);
    if (tightFeasible == looseFeasible) {
        // same verdict (the exact problem lies between the two)
    } else {
        ++t.bandAmbiguous;
    }
    // The result is inside the box exactly, always.
    REQUIRE(r.u.x() >= p.lower.x());
    REQUIRE(r.u.x() <= p.upper.x());
    REQUIRE(r.u.y() >= p.lower.y());
    REQUIRE(r.u.y() <= p.upper.y());

    if (r.status == qp::Status::Optimal) {
        ++t.optimal;
        const oracle::Solution s = oracle::solve(exact);
        double violation = 0;
        for (const auto& l : exact.rows) violation = std::max(violation, l.b - (l.nx * r.u.x() + l.ny * r.u.y()));
        t.maxViolation = std::max(t.maxViolation, violation);
        REQUIRE(violation <= 2e-5);
        if (s.feasible) {
            const double du = std::hypot(r.u.x() - s.x, r.u.y() - s.y);
            t.maxDu = std::max(t.maxDu, du);
            if (du > kAgreeTol) {
                std::printf("disagreement m=%d du=%g solver=(%.9g, %.9g) oracle=(%.9g, %.9g)\n", p.count, du,
                            double(r.u.x()), double(r.u.y()), s.x, s.y);
                for (const auto& l : exact.rows) {
                    std::printf("  row n=(%.9g, %.9g) b=%.9g  slack(solver)=%.3g slack(oracle)=%.3g\n", l.nx, l.ny, l.b,
                                l.nx * r.u.x() + l.ny * r.u.y() - l.b, l.nx * s.x + l.ny * s.y - l.b);
                }
            }
            REQUIRE(du <= kAgreeTol);
        }
        const double kkt = oracle::kktResidual(exact, r.u.x(), r.u.y(), 5e-5);
        t.maxKkt = std::max(t.maxKkt, kkt);
        REQUIRE(kkt <= 2e-3);
    } else {
        ++t.infeasible;
        // Fallback semantics: u is the exact optimum over the box and the kept rows, and each
        // dropped row is infeasible together with the box and the rows kept before it.
        oracle::Qp kept = exact;
        kept.rows.clear();
        for (int i = 0; i < p.count; ++i) {
            const bool dropped = (r.droppedMask >> i) & 1u;
            if (dropped) {
                // Dropping is wrong if row i fits with the box and the rows kept before it even
                // when all of them are tightened by the verdict band.
                oracle::Qp prefix = toOracle(p, kVerdictBand);
                prefix.rows.clear();
                for (const auto& l : kept.rows) prefix.rows.push_back({l.nx, l.ny, l.b + kVerdictBand});
                const auto& li = exact.rows[static_cast<unsigned>(i)];
                prefix.rows.push_back({li.nx, li.ny, li.b + kVerdictBand});
                const oracle::Solution witness = oracle::solve(prefix);
                REQUIRE_MESSAGE(!witness.feasible, "row " << i << " dropped while compatible, witness (" << witness.x
                                                          << ", " << witness.y << ")");
            } else {
                kept.rows.push_back(exact.rows[static_cast<unsigned>(i)]);
            }
        }
        const oracle::Solution s = oracle::solve(kept);
        if (s.feasible) {
            const double du = std::hypot(r.u.x() - s.x, r.u.y() - s.y);
            t.maxDu = std::max(t.maxDu, du);
            REQUIRE(du <= kAgreeTol);
        }
    }
}

void runSweep(int mFirst, int mLast) {
    for (int m = mFirst; m <= mLast; ++m) {
        Generator gen(0xE4A5'0000ull + static_cast<std::uint64_t>(m));
        Tally t;
        for (int k = 0; k < kInstancesPerM; ++k) {
            const bool feasible = (k % 2) == 0;
            const bool weighted = (k % 5) == 0;
            checkInstance(gen.make(m, feasible, weighted), t);
        }
        std::printf(
            "m=%2d  optimal=%6ld infeasible=%6ld ambiguous(band %.0e)=%ld  max|du|=%.2e  maxKKT=%.2e  "
            "maxViolation=%.2e\n",
            m, t.optimal, t.infeasible, kVerdictBand, t.bandAmbiguous, t.maxDu, t.maxKkt, t.maxViolation);
        CHECK(t.optimal + t.infeasible == kInstancesPerM);
        if (m > 0) CHECK(t.infeasible > 0);  // the sweep really covers infeasible instances
        CHECK(t.optimal > 0);
    }
}

qp::Problem unitBox() {
    qp::Problem p;
    p.lower = Vec2f(-1, -1);
    p.upper = Vec2f(1, 1);
    return p;
}

}  // namespace

TEST_CASE("qp matches the brute-force oracle, m = 0..4") { runSweep(0, 4); }
TEST_CASE("qp matches the brute-force oracle, m = 5..8") { runSweep(5, 8); }
TEST_CASE("qp matches the brute-force oracle, m = 9..11") { runSweep(9, 11); }
TEST_CASE("qp matches the brute-force oracle, m = 12..13") { runSweep(12, 13); }
TEST_CASE("qp matches the brute-force oracle, m = 14..15") { runSweep(14, 15); }
TEST_CASE("qp matches the brute-force oracle, m = 16") { runSweep(16, 16); }

TEST_CASE("qp degenerate cases") {
    SUBCASE("target already feasible is returned unchanged") {
        qp::Problem p = unitBox();
        p.target = Vec2f(0.3f, -0.2f);
        p.count = 1;
        p.rows[0] = {Vec2f(1, 0), -0.5f};
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.x() == 0.3f);
        CHECK(r.u.y() == -0.2f);
    }
    SUBCASE("target outside the box is clamped") {
        qp::Problem p = unitBox();
        p.target = Vec2f(5, -7);
        const auto r = qp::solve(p);
        CHECK(r.u.x() == 1.0f);
        CHECK(r.u.y() == -1.0f);
    }
    SUBCASE("vertex optimum of two rows") {
        qp::Problem p = unitBox();
        p.target = Vec2f(0, 0);
        p.count = 2;
        p.rows[0] = {Vec2f(1, 0), 0.5f};   // x >= 0.5
        p.rows[1] = {Vec2f(0, 1), 0.25f};  // y >= 0.25
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.x() == doctest::Approx(0.5).epsilon(1e-6));
        CHECK(r.u.y() == doctest::Approx(0.25).epsilon(1e-6));
    }
    SUBCASE("duplicate rows behave as one") {
        qp::Problem p = unitBox();
        p.count = 3;
        p.rows[0] = {Vec2f(1, 1), 1.0f};
        p.rows[1] = {Vec2f(1, 1), 1.0f};
        p.rows[2] = {Vec2f(2, 2), 2.0f};
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.x() == doctest::Approx(0.5).epsilon(1e-6));
        CHECK(r.u.y() == doctest::Approx(0.5).epsilon(1e-6));
    }
    SUBCASE("parallel rows forming a strip") {
        qp::Problem p = unitBox();
        p.target = Vec2f(0, 0.9f);
        p.count = 2;
        p.rows[0] = {Vec2f(0, 1), 0.2f};    // y >= 0.2
        p.rows[1] = {Vec2f(0, -1), -0.4f};  // y <= 0.4
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.y() == doctest::Approx(0.4).epsilon(1e-6));
    }
    SUBCASE("parallel contradictory rows are infeasible; the first is kept") {
        qp::Problem p = unitBox();
        p.count = 2;
        p.rows[0] = {Vec2f(0, 1), 0.5f};   // y >= 0.5
        p.rows[1] = {Vec2f(0, -1), 0.0f};  // y <= 0
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Infeasible);
        CHECK(r.droppedMask == 0b10u);
        CHECK(r.u.y() == doctest::Approx(0.5).epsilon(1e-6));
    }
    SUBCASE("zero rows: satisfied when offset <= 0, dropped otherwise") {
        qp::Problem p = unitBox();
        p.target = Vec2f(0.1f, 0.1f);
        p.count = 2;
        p.rows[0] = {Vec2f(0, 0), -1.0f};
        p.rows[1] = {Vec2f(0, 0), 0.0f};
        auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.x() == 0.1f);
        p.rows[1] = {Vec2f(0, 0), 0.5f};
        r = qp::solve(p);
        CHECK(r.status == qp::Status::Infeasible);
        CHECK(r.droppedMask == 0b10u);
        CHECK(r.u.x() == 0.1f);
    }
    SUBCASE("a box of zero width") {
        qp::Problem p = unitBox();
        p.lower = Vec2f(0.5f, -1);
        p.upper = Vec2f(0.5f, 1);
        p.target = Vec2f(0, 0);
        p.count = 1;
        p.rows[0] = {Vec2f(1, 1), 0.8f};  // y >= 0.3 on x = 0.5
        auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        CHECK(r.u.x() == 0.5f);
        CHECK(r.u.y() == doctest::Approx(0.3).epsilon(1e-5));
        p.rows[0] = {Vec2f(1, 0), 0.6f};  // x >= 0.6: impossible
        r = qp::solve(p);
        CHECK(r.status == qp::Status::Infeasible);
    }
    SUBCASE("weighted cost moves the cheaper input") {
        qp::Problem p = unitBox();
        p.weight = Vec2f(1.0f, 100.0f);
        p.count = 1;
        p.rows[0] = {Vec2f(1, 1), 0.5f};
        const auto r = qp::solve(p);
        CHECK(r.status == qp::Status::Optimal);
        // KKT: (x, y) = lambda/2 (1/1, 1/100), x + y = 0.5
        CHECK(r.u.x() == doctest::Approx(0.5 * 100.0 / 101.0).epsilon(1e-5));
        CHECK(r.u.y() == doctest::Approx(0.5 * 1.0 / 101.0).epsilon(1e-5));
    }
    SUBCASE("invalid input gives a finite in-box fallback") {
        qp::Problem p = unitBox();
        p.target = Vec2f(NAN, 0.5f);
        auto r = qp::solve(p);
        CHECK(r.status == qp::Status::InvalidInput);
        CHECK(std::isfinite(r.u.x()));
        p = unitBox();
        p.count = 1;
        p.rows[0] = {Vec2f(INFINITY, 0), 1.0f};
        r = qp::solve(p);
        CHECK(r.status == qp::Status::InvalidInput);
        p = unitBox();
        p.count = qp::kMaxHalfPlanes + 1;
        CHECK(qp::solve(p).status == qp::Status::InvalidInput);
        // Found by fuzz_qp: a huge finite target overflowed the line projection to NaN.
        p = unitBox();
        p.target = Vec2f(-1.7e38f, -2.0e38f);
        p.count = 1;
        p.rows[0] = {Vec2f(12.0f, 12.0f), 12.0f};
        r = qp::solve(p);
        CHECK(r.status == qp::Status::InvalidInput);
        p = unitBox();
        p.weight = Vec2f(0, 1);
        CHECK(qp::solve(p).status == qp::Status::InvalidInput);
        p = unitBox();
        p.lower = Vec2f(1, 0);
        p.upper = Vec2f(-1, 0);
        CHECK(qp::solve(p).status == qp::Status::InvalidInput);
    }
}

namespace {

bool sameBits(const qp::Result& a, const qp::Result& b) {
    return a.status == b.status && a.droppedMask == b.droppedMask && a.dropped == b.dropped &&
           std::bit_cast<std::uint32_t>(a.u.x()) == std::bit_cast<std::uint32_t>(b.u.x()) &&
           std::bit_cast<std::uint32_t>(a.u.y()) == std::bit_cast<std::uint32_t>(b.u.y());
}

/// Rows that stress ties and tolerances: duplicates, parallel and anti-parallel pairs, nearly
/// parallel pairs, zero rows and rows through the target.
void degenerate(qp::BasicProblem<32>& p, Generator& gen) {
    for (int i = 0; i < p.count; ++i) {
        const double pick = gen.uni(0.0, 1.0);
        auto& r = p.rows[static_cast<unsigned>(i)];
        if (i > 0 && pick < 0.15) {
            r = p.rows[static_cast<unsigned>(i - 1)];  // duplicate
        } else if (i > 0 && pick < 0.25) {
            const auto& q = p.rows[static_cast<unsigned>(i - 1)];
            r = {-q.normal, -q.offset - float(gen.uni(-0.01, 0.3))};  // anti-parallel: a strip or a gap
        } else if (i > 0 && pick < 0.35) {
            const auto& q = p.rows[static_cast<unsigned>(i - 1)];
            r = {q.normal + Vec2f(float(gen.uni(-1e-6, 1e-6)), float(gen.uni(-1e-6, 1e-6))), q.offset};
        } else if (pick < 0.40) {
            r = {Vec2f::Zero(), float(gen.uni(-1e-5, 2e-5))};  // zero row
        } else if (pick < 0.45) {
            r.offset = r.normal.dot(p.target);  // through the target
        }
    }
}

}  // namespace

TEST_CASE("the four-row and the one-row kernels give the same bits") {
    // The MCU runs the one-row kernel; x86-64 hosts run the four-row one from 8 rows on (see
    // qp2.hpp). Same bits keep the SIL host and the firmware bit-exact.
    Generator gen(0xB17E'0000ull);
    long compared = 0, differing = 0;
    for (int m = 0; m <= 32; ++m) {
        for (int k = 0; k < 20000; ++k) {
            const qp::Problem a = gen.make(m <= 16 ? m : 16, (k % 2) == 0, (k % 5) == 0);
            const qp::Problem b = gen.make(m <= 16 ? 0 : m - 16, (k % 2) == 0, false);
            qp::BasicProblem<32> p;
            p.target = a.target;
            p.weight = a.weight;
            p.lower = a.lower;
            p.upper = a.upper;
            p.count = m;
            for (int i = 0; i < m; ++i) {
                p.rows[static_cast<unsigned>(i)] =
                    i < 16 ? a.rows[static_cast<unsigned>(i)] : b.rows[static_cast<unsigned>(i - 16)];
            }
            if (k % 3 == 0) degenerate(p, gen);
            if (k % 97 == 0) p.upper.x() = p.lower.x();  // a box of zero width
            const qp::Result one = qp::detail::solvePortable(qp::viewOf(p));
            const qp::Result four = qp::detail::solveWide(qp::viewOf(p));
            const qp::Result chosen = qp::solve(p);
            ++compared;
            if (!sameBits(one, four) || !sameBits(one, chosen)) {
                if (++differing <= 5) {
                    std::printf("kernels differ: m=%d k=%d one=(%.9g, %.9g) s%d four=(%.9g, %.9g) s%d\n", m, k,
                                double(one.u.x()), double(one.u.y()), int(one.status), double(four.u.x()),
                                double(four.u.y()), int(four.status));
                }
            }
        }
    }
    std::printf("kernels compared on %ld problems (m = 0..32): %ld differ\n", compared, differing);
    CHECK(differing == 0);
}
