// SPDX-License-Identifier: MIT
// Common tangents against their defining properties, worked out in double: the segment touches
// both circles (each centre at its radius from the line, the normals perpendicular to it), the
// circles lie on the side the turning directions say, its length is the analytic one, and it
// exists exactly when the circles allow it. turnAngle against atan2 in double.
#include <doctest/doctest.h>

#include <cmath>

#include "earshot/nav/tangent.hpp"
#include "lcg.hpp"

using earshot::Vec2f;
namespace nav = earshot::nav;

namespace {

constexpr double kPi = 3.14159265358979323846;

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

/// Checks one tangent from circle (ci, ri) turning si to circle (cj, rj) turning sj. Returns
/// whether the implementation produced one; `decided` is false when the configuration lies too
/// close to the existence boundary for the float result to be held to it.
bool checkTangent(const Vec2f& ci, double ri, int si, const Vec2f& cj, double rj, int sj, int& decided) {
    const double dx = static_cast<double>(cj.x()) - ci.x();
    const double dy = static_cast<double>(cj.y()) - ci.y();
    const double l = std::hypot(dx, dy);
    const double sigma = si == sj ? 1.0 : -1.0;
    // Outer tangents (sigma = 1) need neither circle inside the other; crossing tangents
    // (sigma = -1) need the circles apart.
    const double need = sigma > 0 ? std::fabs(ri - rj) : ri + rj;
    nav::Tangent t;
    const bool got = nav::tangent(ci, static_cast<float>(ri), si, cj, static_cast<float>(rj), sj, t);
    if (std::fabs(l - need) < 1e-3 || l < 1e-3) {
        return got;  // at the boundary: either answer is right
    }
    ++decided;
    const bool exists = l > need;
    CHECK(got == exists);
    if (!got || !exists) return got;
    const double tol = 2e-5 * (1.0 + l + ri + rj);
    // Departure and arrival on their circles, along the returned normals.
    const double nix = t.departNormal.x(), niy = t.departNormal.y();
    const double njx = t.arriveNormal.x(), njy = t.arriveNormal.y();
    CHECK(std::hypot(nix, niy) == doctest::Approx(1.0).epsilon(1e-5));
    CHECK(std::hypot(njx, njy) == doctest::Approx(1.0).epsilon(1e-5));
    CHECK(std::fabs(t.depart.x() - (ci.x() + ri * nix)) < tol);
    CHECK(std::fabs(t.depart.y() - (ci.y() + ri * niy)) < tol);
    CHECK(std::fabs(t.arrive.x() - (cj.x() + rj * njx)) < tol);
    CHECK(std::fabs(t.arrive.y() - (cj.y() + rj * njy)) < tol);
    // Length: the analytic one, and the distance between the two points.
    const double exact = std::sqrt(l * l - (ri - sigma * rj) * (ri - sigma * rj));
    const double ex = static_cast<double>(t.arrive.x()) - t.depart.x();
    const double ey = static_cast<double>(t.arrive.y()) - t.depart.y();
    const double len = std::hypot(ex, ey);
    CHECK(std::fabs(t.lengthM - exact) < tol);
    CHECK(std::fabs(len - exact) < tol);
    if (len < 1e-2) return got;  // a line through two nearly equal points has no direction to check
    const double ux = ex / len, uy = ey / len;
    // Tangent: both normals perpendicular to the segment, and each centre at its radius from
    // the line, on the robot's left when it turns counter-clockwise (+1), on its right for -1.
    CHECK(std::fabs(nix * ux + niy * uy) < 1e-4 * (1.0 + l));
    CHECK(std::fabs(njx * ux + njy * uy) < 1e-4 * (1.0 + l));
    const double sideI =
        cross(ux, uy, ci.x() - static_cast<double>(t.depart.x()), ci.y() - static_cast<double>(t.depart.y()));
    const double sideJ =
        cross(ux, uy, cj.x() - static_cast<double>(t.arrive.x()), cj.y() - static_cast<double>(t.arrive.y()));
    CHECK(std::fabs(sideI - si * ri) < 1e-4 * (1.0 + l));
    CHECK(std::fabs(sideJ - sj * rj) < 1e-4 * (1.0 + l));
    return got;
}

}  // namespace

TEST_CASE("tangent: random circle pairs, all four direction pairs, against the tangent's properties") {
    support::Lcg rng{12};
    int decided = 0;
    int found = 0;
    int none = 0;
    for (int k = 0; k < 4000; ++k) {
        const Vec2f ci(static_cast<float>(10.0 * rng.uniform() - 5.0), static_cast<float>(10.0 * rng.uniform() - 5.0));
        // Half of the pairs close together, so that overlaps and containment are common.
        const double spread = k % 2 == 0 ? 3.0 : 10.0;
        const Vec2f cj(static_cast<float>(ci.x() + spread * (rng.uniform() - 0.5)),
                       static_cast<float>(ci.y() + spread * (rng.uniform() - 0.5)));
        const double ri = 2.0 * rng.uniform();
        const double rj = 2.0 * rng.uniform();
        for (const int si : {1, -1}) {
            for (const int sj : {1, -1}) {
                (checkTangent(ci, ri, si, cj, rj, sj, decided) ? found : none) += 1;
            }
        }
    }
    MESSAGE("tangents: " << decided << " decided, " << found << " found, " << none << " none");
    CHECK(decided > 15000);
    CHECK(found > 4000);
    CHECK(none > 2000);
}

TEST_CASE("tangent: no tangent when one circle contains the other, no crossing tangent when they overlap") {
    nav::Tangent t;
    const Vec2f a(1.0f, 2.0f);
    const Vec2f b(1.5f, 2.0f);  // 0.5 apart
    for (const int si : {1, -1}) {
        for (const int sj : {1, -1}) {
            CHECK_FALSE(nav::tangent(a, 2.0f, si, b, 1.0f, sj, t));  // b's circle inside a's
            CHECK_FALSE(nav::tangent(b, 1.0f, si, a, 2.0f, sj, t));
            CHECK_FALSE(nav::tangent(a, 1.0f, si, a, 1.0f, sj, t));  // the same circle
        }
    }
    // Overlapping (0.5 apart, radii 0.4 and 0.3): the outer tangents exist, the crossing ones not.
    CHECK(nav::tangent(a, 0.4f, 1, b, 0.3f, 1, t));
    CHECK(nav::tangent(a, 0.4f, -1, b, 0.3f, -1, t));
    CHECK_FALSE(nav::tangent(a, 0.4f, 1, b, 0.3f, -1, t));
    CHECK_FALSE(nav::tangent(a, 0.4f, -1, b, 0.3f, 1, t));
}

TEST_CASE("tangent: point to circle, circle to point, point to point") {
    support::Lcg rng{5};
    int decided = 0;
    for (int k = 0; k < 2000; ++k) {
        const Vec2f p(static_cast<float>(8.0 * rng.uniform() - 4.0), static_cast<float>(8.0 * rng.uniform() - 4.0));
        const Vec2f c(static_cast<float>(8.0 * rng.uniform() - 4.0), static_cast<float>(8.0 * rng.uniform() - 4.0));
        const double r = 3.0 * rng.uniform();
        for (const int si : {1, -1}) {
            for (const int sj : {1, -1}) {
                const bool fromPoint = checkTangent(p, 0.0, si, c, r, sj, decided);
                const bool toPoint = checkTangent(c, r, si, p, 0.0, sj, decided);
                CHECK(fromPoint == toPoint);  // both exist exactly when the point is outside
            }
        }
        nav::Tangent t;
        if (nav::tangent(p, 0.0f, 1, c, static_cast<float>(r), 1, t)) {
            CHECK(t.depart == p);  // a point departs from itself
        }
        if (nav::tangent(c, static_cast<float>(r), -1, p, 0.0f, -1, t)) {
            CHECK(t.arrive == p);
        }
    }
    CHECK(decided > 12000);
    nav::Tangent t;
    REQUIRE(nav::tangent(Vec2f(0.0f, 0.0f), 0.0f, 1, Vec2f(3.0f, 4.0f), 0.0f, 1, t));
    CHECK(t.lengthM == doctest::Approx(5.0f));
    // A point inside the circle has no tangent either way.
    CHECK_FALSE(nav::tangent(Vec2f(0.1f, 0.0f), 0.0f, 1, Vec2f(0.0f, 0.0f), 1.0f, 1, t));
    CHECK_FALSE(nav::tangent(Vec2f(0.0f, 0.0f), 1.0f, -1, Vec2f(0.1f, 0.0f), 0.0f, 1, t));
}

TEST_CASE("turnAngle: the angle turned in a direction, against atan2 in double") {
    support::Lcg rng{9};
    double worst = 0.0;
    for (int k = 0; k < 20000; ++k) {
        const double a = 2.0 * kPi * rng.uniform();
        const double b = 2.0 * kPi * rng.uniform();
        const Vec2f from(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)));
        const Vec2f to(static_cast<float>(std::cos(b)), static_cast<float>(std::sin(b)));
        for (const int dir : {1, -1}) {
            const double expected = std::fmod(dir * (b - a) + 4.0 * kPi, 2.0 * kPi);
            const double got = nav::turnAngle(from, to, dir);
            CHECK(got >= 0.0);
            CHECK(got < 2.0 * kPi);
            if (expected > 2.0 * kPi - 2e-3 || expected < 1e-6) {
                CHECK((got < 2e-3 || got > 2.0 * kPi - 2e-3));  // next to no turn: either end
                continue;
            }
            worst = std::fmax(worst, std::fabs(got - expected));
            CHECK(std::fabs(got - expected) < 2e-5);
        }
    }
    MESSAGE("turnAngle: worst error " << worst << " rad");
    CHECK(worst < 2e-5);
    // By hand: a quarter turn left is three quarters right; a half turn is the same both ways.
    CHECK(nav::turnAngle(Vec2f(1.0f, 0.0f), Vec2f(0.0f, 1.0f), 1) == doctest::Approx(kPi / 2));
    CHECK(nav::turnAngle(Vec2f(1.0f, 0.0f), Vec2f(0.0f, 1.0f), -1) == doctest::Approx(3 * kPi / 2));
    CHECK(nav::turnAngle(Vec2f(1.0f, 0.0f), Vec2f(-1.0f, 0.0f), 1) == doctest::Approx(kPi));
    CHECK(nav::turnAngle(Vec2f(1.0f, 0.0f), Vec2f(-1.0f, 0.0f), -1) == doctest::Approx(kPi));
    CHECK(nav::turnAngle(Vec2f(0.0f, 1.0f), Vec2f(0.0f, 1.0f), 1) == 0.0f);
}
