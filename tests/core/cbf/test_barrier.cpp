// SPDX-License-Identifier: MIT
// Barriers against central finite differences of an independent double-precision h1 (the
// paper's eq. for the rotated ellipse, written directly), along the augmented unicycle dynamics.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "earshot/cbf/backstepping.hpp"
#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/cbf/segment_barrier.hpp"
#include "earshot/math/scalar.hpp"

using earshot::Mat2f;
using earshot::UnicycleState;
using earshot::Vec2f;
namespace cbf = earshot::cbf;

namespace {

struct Shape {
    double cx, cy, a, b, phi;  // circle: a == b
};

struct S {
    double x, y, v, th;
};

// Paper eq. (h1_ellipse), double precision.
double h1(const Shape& e, double x, double y) {
    const double c = std::cos(e.phi), s = std::sin(e.phi);
    const double u = (c * (x - e.cx) + s * (y - e.cy)) / e.a;
    const double w = (-s * (x - e.cx) + c * (y - e.cy)) / e.b;
    return u * u + w * w - 1.0;
}

constexpr double kEpsIn = 1e-6;
constexpr double kEpsOut = 1e-4;

// Lf h1 = d/dt h1 along (v cos, v sin): a central difference in time.
double lfH1(const Shape& e, const S& s) {
    const double dx = s.v * std::cos(s.th), dy = s.v * std::sin(s.th);
    return (h1(e, s.x + kEpsIn * dx, s.y + kEpsIn * dy) - h1(e, s.x - kEpsIn * dx, s.y - kEpsIn * dy)) / (2 * kEpsIn);
}

double h2(const Shape& e, const S& s, double c1) { return c1 * h1(e, s.x, s.y) + lfH1(e, s); }

struct Reference {
    double h1, gx, gy, h2, lfH2, lgA, lgOmega;
};

Reference reference(const Shape& e, const S& s, double c1) {
    Reference r{};
    r.h1 = h1(e, s.x, s.y);
    r.gx = (h1(e, s.x + kEpsOut, s.y) - h1(e, s.x - kEpsOut, s.y)) / (2 * kEpsOut);
    r.gy = (h1(e, s.x, s.y + kEpsOut) - h1(e, s.x, s.y - kEpsOut)) / (2 * kEpsOut);
    r.h2 = h2(e, s, c1);
    // f moves x, y only (dv = dtheta = 0 in the drift).
    const double fx = s.v * std::cos(s.th), fy = s.v * std::sin(s.th);
    S plus = s, minus = s;
    plus.x += kEpsOut * fx;
    plus.y += kEpsOut * fy;
    minus.x -= kEpsOut * fx;
    minus.y -= kEpsOut * fy;
    r.lfH2 = (h2(e, plus, c1) - h2(e, minus, c1)) / (2 * kEpsOut);
    // g: a drives v, omega drives theta.
    plus = s;
    minus = s;
    plus.v += kEpsOut;
    minus.v -= kEpsOut;
    r.lgA = (h2(e, plus, c1) - h2(e, minus, c1)) / (2 * kEpsOut);
    plus = s;
    minus = s;
    plus.th += kEpsOut;
    minus.th -= kEpsOut;
    r.lgOmega = (h2(e, plus, c1) - h2(e, minus, c1)) / (2 * kEpsOut);
    return r;
}

// Float results vs double reference: relative to the size of the quantity, with a floor.
void checkClose(double got, double want, double scale, const char* what) {
    const double tol = 2e-4 * std::max(1.0, scale);
    INFO(what << ": got " << got << " want " << want);
    CHECK(std::fabs(got - want) <= tol);
}

void checkAgainstReference(bool ellipse, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double c1 = 3.0, c2 = 1.0;
    for (int k = 0; k < 2000; ++k) {
        Shape e{};
        e.cx = 10 * u01(rng) - 5;
        e.cy = 10 * u01(rng) - 5;
        e.b = 0.2 + 0.8 * u01(rng);
        e.a = ellipse ? e.b * (1.0 + 1.5 * u01(rng)) : e.b;
        e.phi = ellipse ? (2 * u01(rng) - 1) * M_PI : 0.0;
        S s{};
        const double ang = 2 * M_PI * u01(rng);
        const double dist = e.b * (0.5 + 3.0 * u01(rng));
        s.x = e.cx + dist * std::cos(ang);
        s.y = e.cy + dist * std::sin(ang);
        s.v = 3.0 * u01(rng) - 1.0;
        // Every fifth heading sits within 1e-3 of +-pi, where wrapping bugs show.
        s.th = (k % 5 == 0) ? (k % 10 == 0 ? 1 : -1) * (M_PI - 1e-3 * u01(rng)) : (2 * u01(rng) - 1) * M_PI;

        const Vec2f center(float(e.cx), float(e.cy));
        const cbf::QuadraticBarrier barrier = ellipse ? cbf::makeEllipse(center, float(e.a), float(e.b), float(e.phi))
                                                      : cbf::makeCircle(center, float(e.b));
        const UnicycleState state{float(s.x), float(s.y), float(s.v), float(s.th)};
        const cbf::BarrierEvaluation got = cbf::evaluate(barrier, state, float(c1), float(c2));
        const Reference want = reference(e, s, c1);

        const double gScale = std::hypot(want.gx, want.gy);
        checkClose(got.h1, want.h1, std::fabs(want.h1), "h1");
        checkClose(got.gradH1.x(), want.gx, gScale, "dh1/dx");
        checkClose(got.gradH1.y(), want.gy, gScale, "dh1/dy");
        checkClose(got.h2, want.h2, std::fabs(want.h2) + gScale, "h2");
        checkClose(got.lfH2, want.lfH2, std::fabs(want.lfH2) + gScale, "Lf h2");
        checkClose(got.lgH2.x(), want.lgA, gScale, "Lg h2 [a]");
        checkClose(got.lgH2.y(), want.lgOmega, gScale * (1 + std::fabs(s.v)), "Lg h2 [omega]");
        checkClose(got.rhs, -want.lfH2 - c2 * want.h2, std::fabs(want.lfH2) + std::fabs(want.h2) + gScale, "rhs");
    }
}

}  // namespace

TEST_CASE("circle barrier matches finite differences") { checkAgainstReference(false, 11); }
TEST_CASE("rotated ellipse barrier matches finite differences") { checkAgainstReference(true, 12); }

TEST_CASE("Hessian of h1 matches finite differences of the gradient") {
    const Shape e{0.5, -0.3, 1.3, 0.6, 0.7};
    const auto barrier = cbf::makeEllipse(Vec2f(0.5f, -0.3f), 1.3f, 0.6f, 0.7f);
    // h1's Hessian is 2Q; compare with second differences of the double h1.
    const double x = 1.1, y = 0.4, eps = 1e-4;
    const double hxx = (h1(e, x + eps, y) - 2 * h1(e, x, y) + h1(e, x - eps, y)) / (eps * eps);
    const double hyy = (h1(e, x, y + eps) - 2 * h1(e, x, y) + h1(e, x, y - eps)) / (eps * eps);
    const double hxy =
        (h1(e, x + eps, y + eps) - h1(e, x + eps, y - eps) - h1(e, x - eps, y + eps) + h1(e, x - eps, y - eps)) /
        (4 * eps * eps);
    CHECK(2.0 * barrier.q(0, 0) == doctest::Approx(hxx).epsilon(1e-4));
    CHECK(2.0 * barrier.q(1, 1) == doctest::Approx(hyy).epsilon(1e-4));
    CHECK(2.0 * barrier.q(0, 1) == doctest::Approx(hxy).epsilon(1e-4));
    CHECK(barrier.q(0, 1) == barrier.q(1, 0));
}

TEST_CASE("ellipse with aspect 1 equals the circle, the aspect-1.8 ellipse contains it") {
    const Vec2f c(1.0f, 2.0f);
    const auto circle = cbf::makeCircle(c, 0.4f);
    const auto same = cbf::makeEllipse(c, 0.4f, 0.4f, 1.234f);
    CHECK(same.q(0, 0) == doctest::Approx(circle.q(0, 0)).epsilon(1e-5));
    CHECK(same.q(0, 1) == doctest::Approx(0.0).epsilon(1e-5));
    const auto wide = cbf::makeEllipse(c, 1.8f * 0.4f, 0.4f, 0.3f);
    for (int k = 0; k < 64; ++k) {
        const float a = 0.1f * float(k);
        const UnicycleState onCircle{c.x() + 0.4f * std::cos(a), c.y() + 0.4f * std::sin(a), 0, 0};
        CHECK(cbf::evaluate(wide, onCircle, 3, 1).h1 <= 1e-5f);  // on the circle = inside the ellipse
    }
}

TEST_CASE("at v = 0 the steering column of Lg h2 vanishes (the deadlock pitfall)") {
    const auto b = cbf::makeCircle(Vec2f(0, 0), 0.5f);
    const auto e = cbf::evaluate(b, UnicycleState{-1.0f, 0.0f, 0.0f, 0.0f}, 3, 1);
    CHECK(e.lgH2.y() == 0.0f);
    CHECK(e.lfH2 == 0.0f);
    CHECK(e.h2 == doctest::Approx(3.0f * e.h1));
}

// ---- Generic references: walls (capsules) and time-varying (inflating) barriers ----------
#include <functional>

namespace {

using H1Fn = std::function<double(double x, double y, double t)>;

struct GenericReference {
    double h1, gx, gy, h2, lfH2, lgA, lgOmega;
};

// h2 = c1 h1 + dh1/dt along the drift (time included); Lf h2 the drift derivative of h2,
// Lg h2 its derivatives in v and theta; all by central differences of the double h1.
GenericReference genericReference(const H1Fn& h, const S& s, double t, double c1) {
    auto h2 = [&](const S& q, double tq) {
        const double dx = q.v * std::cos(q.th), dy = q.v * std::sin(q.th);
        return c1 * h(q.x, q.y, tq) + (h(q.x + kEpsIn * dx, q.y + kEpsIn * dy, tq + kEpsIn) -
                                       h(q.x - kEpsIn * dx, q.y - kEpsIn * dy, tq - kEpsIn)) /
                                          (2 * kEpsIn);
    };
    GenericReference r{};
    r.h1 = h(s.x, s.y, t);
    r.gx = (h(s.x + kEpsOut, s.y, t) - h(s.x - kEpsOut, s.y, t)) / (2 * kEpsOut);
    r.gy = (h(s.x, s.y + kEpsOut, t) - h(s.x, s.y - kEpsOut, t)) / (2 * kEpsOut);
    r.h2 = h2(s, t);
    const double fx = s.v * std::cos(s.th), fy = s.v * std::sin(s.th);
    S plus = s, minus = s;
    plus.x += kEpsOut * fx;
    plus.y += kEpsOut * fy;
    minus.x -= kEpsOut * fx;
    minus.y -= kEpsOut * fy;
    r.lfH2 = (h2(plus, t + kEpsOut) - h2(minus, t - kEpsOut)) / (2 * kEpsOut);
    plus = s;
    minus = s;
    plus.v += kEpsOut;
    minus.v -= kEpsOut;
    r.lgA = (h2(plus, t) - h2(minus, t)) / (2 * kEpsOut);
    plus = s;
    minus = s;
    plus.th += kEpsOut;
    minus.th -= kEpsOut;
    r.lgOmega = (h2(plus, t) - h2(minus, t)) / (2 * kEpsOut);
    return r;
}

void compareGeneric(const cbf::BarrierEvaluation& got, const GenericReference& want, const S& s) {
    const double gScale = std::hypot(want.gx, want.gy);
    checkClose(got.h1, want.h1, std::fabs(want.h1), "h1");
    checkClose(got.gradH1.x(), want.gx, gScale, "dh1/dx");
    checkClose(got.gradH1.y(), want.gy, gScale, "dh1/dy");
    checkClose(got.h2, want.h2, std::fabs(want.h2) + gScale, "h2");
    checkClose(got.lfH2, want.lfH2, std::fabs(want.lfH2) + gScale, "Lf h2");
    checkClose(got.lgH2.x(), want.lgA, gScale, "Lg h2 [a]");
    checkClose(got.lgH2.y(), want.lgOmega, gScale * (1 + std::fabs(s.v)), "Lg h2 [omega]");
}

S randomState(std::mt19937_64& rng, double cx, double cy, double spread) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    S s{};
    s.x = cx + spread * (2 * u01(rng) - 1);
    s.y = cy + spread * (2 * u01(rng) - 1);
    s.v = 3.0 * u01(rng) - 1.0;
    s.th = (2 * u01(rng) - 1) * M_PI;
    return s;
}

}  // namespace

TEST_CASE("wall (capsule) barrier matches finite differences beside and beyond the segment") {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int k = 0; k < 3000; ++k) {
        const double ax = 4 * u01(rng), ay = 4 * u01(rng);
        const double bx = ax + 3 * (u01(rng) - 0.5), by = ay + 3 * (u01(rng) - 0.5);
        const double R = 0.1 + 0.3 * u01(rng);
        const H1Fn h = [&](double x, double y, double) {
            // Independent distance to a segment: minimise over the parameter by formula.
            const double ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
            double t = ((x - ax) * ex + (y - ay) * ey) / l2;
            t = std::min(1.0, std::max(0.0, t));
            const double qx = ax + t * ex, qy = ay + t * ey;
            return ((x - qx) * (x - qx) + (y - qy) * (y - qy)) / (R * R) - 1.0;
        };
        const S s = randomState(rng, 0.5 * (ax + bx), 0.5 * (ay + by), 2.5);
        // Skip states within FD reach of the region boundaries, where the Hessian jumps.
        const double ex = bx - ax, ey = by - ay;
        const double sPar = ((s.x - ax) * ex + (s.y - ay) * ey) / (ex * ex + ey * ey);
        if (std::fabs(sPar) < 0.02 || std::fabs(sPar - 1) < 0.02) continue;
        const cbf::SegmentBarrier seg{Vec2f(float(ax), float(ay)), Vec2f(float(bx), float(by)), float(R)};
        const UnicycleState state{float(s.x), float(s.y), float(s.v), float(s.th)};
        const auto g = cbf::geometryOf(seg, state.position());
        const auto got = cbf::evaluate(g, state, std::cos(float(s.th)), std::sin(float(s.th)), 3.0f, 1.0f);
        compareGeneric(got, genericReference(h, s, 0.0, 3.0), s);
    }
}

TEST_CASE("inflating barriers: the time terms match finite differences in time") {
    std::mt19937_64 rng(22);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (const bool ellipse : {false, true}) {
        for (int k = 0; k < 2000; ++k) {
            const double cx = 2 * u01(rng), cy = 2 * u01(rng);
            const double r = 0.2 + 0.5 * u01(rng), aspect = ellipse ? 1.8 : 1.0;
            const double delta0 = 0.2 * u01(rng), w = 2.0 * u01(rng) - 1.0;  // inflation rate, m/s
            const double phi = ellipse ? (2 * u01(rng) - 1) * M_PI : 0.0;
            const H1Fn h = [&](double x, double y, double t) {
                const double A = aspect * r + delta0 + w * t, B = r + delta0 + w * t;
                const double c = std::cos(phi), sn = std::sin(phi);
                const double u = (c * (x - cx) + sn * (y - cy)) / A, v = (-sn * (x - cx) + c * (y - cy)) / B;
                return u * u + v * v - 1.0;
            };
            const S s = randomState(rng, cx, cy, 3.0 * r);
            const float A = float(aspect * r + delta0), B = float(r + delta0);
            const auto barrier = cbf::makeEllipse(Vec2f(float(cx), float(cy)), A, B, float(phi));
            Mat2f dQ, d2Q;
            cbf::ellipseInflationDerivatives(A, B, float(phi), &dQ, &d2Q);
            const UnicycleState state{float(s.x), float(s.y), float(s.v), float(s.th)};
            const auto g = cbf::geometryOf(barrier, state.position(), dQ * float(w), d2Q * float(w * w));
            const auto got = cbf::evaluate(g, state, std::cos(float(s.th)), std::sin(float(s.th)), 3.0f, 1.0f);
            compareGeneric(got, genericReference(h, s, 0.0, 3.0), s);
        }
    }
}
