// SPDX-License-Identifier: MIT
// The tick's shortcuts against independent computations: rows left out of the QP hold over the
// whole input box and leave its solution unchanged; the memoised directions, the scalar growing
// geometry and the probe's measures reused by the held step give the full computation's bits.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/qp/qp2.hpp"
#include "earshot/safety/barrier_rows.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "filter_calls.hpp"
#include "qp_oracle.hpp"

using earshot::Mat2f;
using earshot::UnicycleState;
using earshot::Vec2f;
namespace cbf = earshot::cbf;
namespace math = earshot::math;
namespace qp = earshot::qp;
namespace safety = earshot::safety;

namespace {

std::uint32_t bits(float x) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

bool same(float a, float b) { return bits(a) == bits(b); }
bool same(const Vec2f& a, const Vec2f& b) { return same(a.x(), b.x()) && same(a.y(), b.y()); }

/// A random world of 1..16 obstacles and 0..8 walls around the origin, with the -plus options.
struct Case {
    safety::FilterParams params;
    safety::World world;
    safety::FilterInputs in;
};

Case randomCase(std::mt19937_64& rng) {
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    auto range = [&](float lo, float hi) { return lo + (hi - lo) * u01(rng); };
    Case c;
    c.params.mode = u01(rng) < 0.5f ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
    c.params.relax = u01(rng) < 0.7f;
    c.params.goalClearanceM = u01(rng) < 0.5f ? 0.25f : 0.0f;
    c.params.holdMarginM = u01(rng) < 0.5f ? 0.003f : 0.0f;
    c.params.majorCapM = u01(rng) < 0.5f ? 0.1f : 0.0f;
    c.params.c1 = range(1.0f, 4.0f);
    c.params.c2 = range(0.5f, 2.0f);
    c.params.nominal.aMax = range(1.0f, 3.0f);
    c.params.nominal.omegaMax = range(0.5f, 2.0f);
    const int m = 1 + static_cast<int>(u01(rng) * 16.0f) % 16;
    for (int i = 0; i < m; ++i) {
        safety::Obstacle o;
        o.center = Vec2f(range(-6.0f, 6.0f), range(-6.0f, 6.0f));
        o.radiusM = range(0.1f, 0.8f);
        o.dBaseM = u01(rng) < 0.2f ? 0.0f : range(0.0f, 0.3f);
        (void)c.world.obstacles.push(o);
    }
    const int walls = static_cast<int>(u01(rng) * 9.0f) % 9;
    for (int i = 0; i < walls; ++i) {
        const Vec2f a(range(-7.0f, 7.0f), range(-7.0f, 7.0f));
        const Vec2f b = a + Vec2f(range(-4.0f, 4.0f), range(-4.0f, 4.0f));
        (void)c.world.walls.push(safety::Wall{a, b, 0.15f});
    }
    c.in.state = UnicycleState{range(-6.0f, 6.0f), range(-6.0f, 6.0f), range(-0.3f, 1.5f), range(-3.1f, 3.1f)};
    c.in.goal = Vec2f(range(-8.0f, 8.0f), range(-8.0f, 8.0f));
    c.in.risk = u01(rng) < 0.3f ? 0.0f : u01(rng);
    c.in.riskRate = u01(rng) < 0.4f ? 0.0f : range(0.0f, 2.0f);
    return c;
}

void requireSameOutputs(const safety::FilterOutputs& a, const safety::FilterOutputs& b) {
    REQUIRE(same(a.u, b.u));
    REQUIRE(same(a.uNom, b.uNom));
    REQUIRE(a.status == b.status);
    REQUIRE(a.qpStatus == b.qpStatus);
    REQUIRE(a.relaxation == b.relaxation);
    REQUIRE(same(a.inflationScale, b.inflationScale));
    REQUIRE(a.recovering == b.recovering);
    REQUIRE(same(a.vCommandMps, b.vCommandMps));
    REQUIRE(a.barriers.size() == b.barriers.size());
    REQUIRE(a.walls.size() == b.walls.size());
    auto sameReport = [](const safety::BarrierReport& x, const safety::BarrierReport& y) {
        return same(x.h1, y.h1) && same(x.h2, y.h2) && same(x.lgH2, y.lgH2) && same(x.rhs, y.rhs) &&
               same(x.semiMajorM, y.semiMajorM) && same(x.semiMinorM, y.semiMinorM) && same(x.phiRad, y.phiRad) &&
               same(x.gradH1, y.gradH1) && x.dropped == y.dropped;
    };
    for (int i = 0; i < a.barriers.size(); ++i) REQUIRE(sameReport(a.barriers[i], b.barriers[i]));
    for (int i = 0; i < a.walls.size(); ++i) REQUIRE(sameReport(a.walls[i], b.walls[i]));
}

}  // namespace

TEST_CASE("a row left out of the QP holds at every corner and along every edge of the input box") {
    std::mt19937_64 rng(2026);
    int culled = 0;
    int kept = 0;
    int keptSatisfiedEverywhere = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const Case c = randomCase(rng);
        safety::FilterOutputs out;
        safety::RowProblem problem;
        problem.lower = Vec2f(-c.params.nominal.aMax, -c.params.nominal.omegaMax);
        problem.upper = Vec2f(c.params.nominal.aMax, c.params.nominal.omegaMax);
        safety::RowOrder order;
        safety::DirectionMemo memo;
        static safety::BarrierMeasures measures;
        safety::assembleBarrierRows(c.params, c.world, c.in, 1.0f, out, problem, order, memo, measures);
        const int m = c.world.obstacles.size();
        const int total = m + c.world.walls.size();
        bool inQp[safety::kMaxRows] = {};
        for (int k = 0; k < problem.count; ++k) {
            const int origin = order[static_cast<unsigned>(k)];
            if (origin < safety::kGuardRow) inQp[origin] = true;  // a guard row is not its barrier's row
        }
        for (int i = 0; i < total; ++i) {
            const safety::BarrierReport& r = i < m ? out.barriers[i] : out.walls[i - m];
            // In double: the row's slack at the corners and at 64 points along each edge.
            double least = 1e300;
            const double ax = problem.upper.x();
            const double wy = problem.upper.y();
            for (int edge = 0; edge < 4; ++edge) {
                for (int s = 0; s <= 64; ++s) {
                    const double t = -1.0 + 2.0 * s / 64.0;
                    const double a = edge < 2 ? (edge == 0 ? -ax : ax) : t * ax;
                    const double w = edge < 2 ? t * wy : (edge == 2 ? -wy : wy);
                    const double slack = double(r.lgH2.x()) * a + double(r.lgH2.y()) * w - double(r.rhs);
                    least = slack < least ? slack : least;
                }
            }
            if (inQp[i]) {
                ++kept;
                keptSatisfiedEverywhere += least > 0.0 ? 1 : 0;
            } else {
                ++culled;
                REQUIRE(least > 0.0);
            }
        }
    }
    MESSAGE("rows left out: " << culled << ", kept: " << kept
                              << " (of those, holding on the whole box: " << keptSatisfiedEverywhere << ")");
    CHECK(culled > 10000);  // the test exercises the culling
    CHECK(kept > 5000);
}

TEST_CASE("the QP's solution is the same with and without the rows left out") {
    std::mt19937_64 rng(77);
    int compared = 0;
    int withCulled = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const Case c = randomCase(rng);
        safety::FilterOutputs out;
        safety::RowProblem problem;
        problem.lower = Vec2f(-c.params.nominal.aMax, -c.params.nominal.omegaMax);
        problem.upper = Vec2f(c.params.nominal.aMax, c.params.nominal.omegaMax);
        std::uniform_real_distribution<float> u01(0.0f, 1.0f);
        problem.target = Vec2f((2.0f * u01(rng) - 1.0f) * 1.5f * c.params.nominal.aMax,
                               (2.0f * u01(rng) - 1.0f) * 1.5f * c.params.nominal.omegaMax);
        safety::RowOrder order;
        safety::DirectionMemo memo;
        static safety::BarrierMeasures measures;
        safety::assembleBarrierRows(c.params, c.world, c.in, 1.0f, out, problem, order, memo, measures);
        const int m = c.world.obstacles.size();
        const int total = m + c.world.walls.size();
        // Every row, culled or not, from the reports (which carry each barrier's row).
        oracle::Qp full;
        full.tx = problem.target.x();
        full.ty = problem.target.y();
        full.lox = problem.lower.x();
        full.hix = problem.upper.x();
        full.loy = problem.lower.y();
        full.hiy = problem.upper.y();
        for (int i = 0; i < total; ++i) {
            const safety::BarrierReport& r = i < m ? out.barriers[i] : out.walls[i - m];
            const double n = std::hypot(double(r.lgH2.x()), double(r.lgH2.y()));
            if (!(n > 1e-9)) continue;
            full.rows.push_back({r.lgH2.x() / n, r.lgH2.y() / n, r.rhs / n});
        }
        const oracle::Solution best = oracle::solve(full, 1e-9);
        const qp::Result r = qp::solve(problem, qp::Tolerances{});
        if (!best.feasible) {
            continue;  // infeasible: the filter's fallbacks take over, not the QP's optimum
        }
        if (r.status != qp::Status::Optimal) {
            // float vs double at a feasibility boundary only
            CHECK(oracle::isFeasible(full, best.x, best.y, 1e-4));
            continue;
        }
        ++compared;
        withCulled += problem.count < total ? 1 : 0;
        const double scale = 1.0 + std::fabs(best.x) + std::fabs(best.y);
        CHECK(std::fabs(r.u.x() - best.x) <= 2e-3 * scale);
        CHECK(std::fabs(r.u.y() - best.y) <= 2e-3 * scale);
    }
    MESSAGE("compared " << compared << " optima, " << withCulled << " of them with rows left out");
    CHECK(withCulled > 1000);
}

TEST_CASE("impliedByBox against the corners, NaN rows stay in") {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    int implied = 0;
    for (int i = 0; i < 100000; ++i) {
        const Vec2f n(u(rng), u(rng));
        const float offset = 4.0f * u(rng);
        const Vec2f lo(-2.5f, -1.0f);
        const Vec2f hi(2.5f, 1.0f);
        double least = 1e300;
        for (int k = 0; k < 4; ++k) {
            const double a = (k & 1) ? hi.x() : lo.x();
            const double w = (k & 2) ? hi.y() : lo.y();
            const double s = double(n.x()) * a + double(n.y()) * w - offset;
            least = s < least ? s : least;
        }
        const bool claim = safety::impliedByBox(n, offset, lo, hi);
        if (claim) {
            ++implied;
            REQUIRE(least > 0.0);
        }
        // A row satisfied with a clear margin at every corner is recognised.
        const double magnitude = 1.0 + std::fabs(offset) + 2.5 * std::fabs(n.x()) + std::fabs(n.y());
        if (least > 2e-3 * magnitude) REQUIRE(claim);
    }
    CHECK(implied > 1000);
    CHECK_FALSE(safety::impliedByBox(Vec2f(NAN, 0.0f), -100.0f, Vec2f(-1, -1), Vec2f(1, 1)));
    CHECK_FALSE(safety::impliedByBox(Vec2f(0.0f, 0.0f), NAN, Vec2f(-1, -1), Vec2f(1, 1)));
}

TEST_CASE("geometryOfGrowing is the matrix composition, bit for bit") {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (int i = 0; i < 20000; ++i) {
        const float minor = 0.1f + u01(rng);
        const float major = i % 3 == 0 ? minor : minor * (1.0f + 1.5f * u01(rng));
        const float phi = i % 3 == 0 ? 0.0f : 6.2f * u01(rng) - 3.1f;
        const Vec2f center(8.0f * u01(rng) - 4.0f, 8.0f * u01(rng) - 4.0f);
        const Vec2f p(8.0f * u01(rng) - 4.0f, 8.0f * u01(rng) - 4.0f);
        const float rate = 0.6f * u01(rng) - 0.1f;
        const cbf::QuadraticBarrier b = cbf::makeEllipse(center, major, minor, phi);
        Mat2f dQ;
        Mat2f d2Q;
        cbf::ellipseInflationDerivatives(major, minor, phi, &dQ, &d2Q);
        const cbf::BarrierGeometry want = cbf::geometryOf(b, p, dQ * rate, d2Q * (rate * rate));
        const cbf::BarrierGeometry got = cbf::geometryOfGrowing(b, p, major, minor, math::sinCos(phi), rate);
        REQUIRE(same(got.h1, want.h1));
        REQUIRE(same(got.grad, want.grad));
        REQUIRE(same(got.hxx, want.hxx));
        REQUIRE(same(got.hxy, want.hxy));
        REQUIRE(same(got.hyy, want.hyy));
        REQUIRE(same(got.h1Rate, want.h1Rate));
        REQUIRE(same(got.gradRate, want.gradRate));
        REQUIRE(same(got.h1RateRate, want.h1RateRate));
    }
    // A circle's direction {0, 1} is sinCos(0) exactly.
    const math::SinCos zero = math::sinCos(0.0f);
    CHECK(same(zero.sin, 0.0f));
    CHECK(same(zero.cos, 1.0f));
}

TEST_CASE("the direction memo returns the full computation's bits") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    safety::DirectionMemo memo;
    Vec2f centers[safety::kMaxObstacles];
    for (Vec2f& c : centers) c = Vec2f(u(rng), u(rng));
    Vec2f goal(u(rng), u(rng));
    Vec2f a(u(rng), u(rng));
    Vec2f b(u(rng), u(rng));
    for (int step = 0; step < 20000; ++step) {
        // Mostly repeats, sometimes a new goal, a moved obstacle or a signed zero.
        const int slot = static_cast<int>(step % safety::kMaxObstacles);
        if (step % 7 == 0) goal = Vec2f(u(rng), u(rng));
        if (step % 13 == 0) centers[slot] = Vec2f(u(rng), u(rng));
        if (step % 101 == 0) centers[slot] = Vec2f(goal.x(), goal.y());  // zero difference
        if (step % 17 == 0) b = Vec2f(u(rng), u(rng));
        const safety::GoalDirection& d = memo.obstacle(slot, centers[slot], goal);
        const safety::GoalDirection full = safety::goalDirection(centers[slot], goal);
        REQUIRE(same(d.distanceM, full.distanceM));
        REQUIRE(same(d.phiRad, full.phiRad));
        REQUIRE(same(d.axis.sin, full.axis.sin));
        REQUIRE(same(d.axis.cos, full.axis.cos));
        const int wall = step % safety::kMaxWalls;
        REQUIRE(same(memo.wall(wall, a, b), math::atan2(b.y() - a.y(), b.x() - a.x())));
    }
}

TEST_CASE("probe and stepAfterProbe give evaluate's and step's results bit for bit") {
    std::mt19937_64 rng(99);
    int clean = 0;
    int rejected = 0;
    static safety::FilterOutputs probed;
    static safety::FilterOutputs reference;
    static safety::FilterOutputs held;
    for (int trial = 0; trial < 3000; ++trial) {
        Case c = randomCase(rng);
        c.in.riskRate = 0.5f + static_cast<float>(trial % 4);  // a growth probe
        safety::SafetyFilter filter(c.params);
        safety::SafetyFilter fresh(c.params);
        if (filter.probe(c.world, c.in, probed)) {
            ++clean;
            fresh.evaluate(c.world, c.in, reference);
            requireSameOutputs(probed, reference);
            continue;
        }
        ++rejected;
        // The held step: the probe's inputs at rate 0, reusing its measures.
        safety::FilterInputs hold = c.in;
        hold.riskRate = 0.0f;
        filter.stepAfterProbe(c.world, hold, held);
        fresh.step(c.world, hold, reference);
        requireSameOutputs(held, reference);
        REQUIRE(filter.faults().infeasible == fresh.faults().infeasible);
        REQUIRE(filter.fallbackEngaged() == fresh.fallbackEngaged());
        // Other inputs than the probe's: a plain step.
        hold.state.x += 0.01f;
        filter.stepAfterProbe(c.world, hold, held);
        fresh.step(c.world, hold, reference);
        requireSameOutputs(held, reference);
    }
    MESSAGE("clean probes: " << clean << ", rejected: " << rejected);
    CHECK(clean > 300);
    CHECK(rejected > 300);
}
