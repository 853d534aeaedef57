// SPDX-License-Identifier: MIT
// The paper modes' physical fallback (FilterParams::relax off): from a physically clear start
// inside its own barrier (a goal-aligned ellipse or an inflated circle), the robot never enters
// a physical radius, and while it is inside its barrier it never comes closer to one than it was
// when the fallback engaged, less the straight braking distance from the speed it had then.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "earshot/safety/physical_fallback.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "ellipse_reference.hpp"
#include "filter_calls.hpp"
#include "lcg.hpp"
#include "unicycle_reference.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

namespace {

struct Site {
    safety::FilterParams params;
    std::uint32_t dtUs = 100000;
    safety::World world;
    safety::FilterInputs in;  ///< goal and risk (static)
    reference::State start{};
};

/// Path of the braking law a = clamp(-v/dt, +-aMax), held per tick, from speed v >= 0 to rest.
double brakingPath(double v, double dt, double aMax) {
    double s = 0.0;
    for (int k = 0; k < 100000 && v > 1e-9; ++k) {
        const double a = std::min(v / dt, aMax);
        s += v * dt - 0.5 * a * dt * dt;
        v -= a * dt;
    }
    return s;
}

/// The bound derived in docs/safety.md: decelerating at aMax covers (v0^2 - vk^2) / (2 aMax) down
/// to the last tick's speed vk <= aMax dt, which then covers vk dt / 2; the sum is at most
/// v0^2 / (2 aMax) + aMax dt^2 / 8.
double brakingBound(double v, double dt, double aMax) { return v * v / (2.0 * aMax) + aMax * dt * dt / 8.0; }

double physicalDistance(const safety::Obstacle& o, double x, double y) {
    return std::hypot(x - o.center.x(), y - o.center.y()) - o.radiusM;
}

/// h1 of obstacle o's own barrier (the paper's shape at the site's static risk), double precision.
double ownH1(const Site& site, const safety::Obstacle& o, double x, double y) {
    const double d = double(o.dBaseM) * double(site.in.risk);
    const bool ellipse = site.params.mode == safety::BarrierMode::Elliptical;
    const double r = o.radiusM;
    const double phi = std::atan2(double(site.in.goal.y()) - o.center.y(), double(site.in.goal.x()) - o.center.x());
    return reference::ellipseH1(o.center, (ellipse ? double(site.params.aspect) * r : r) + d, r + d, phi, x, y);
}

/// A random site over the documented ranges with a start that is physically clear (by 2 cm) but
/// inside obstacle 0's own barrier, and from which braking straight is clear of every physical
/// radius by 1 cm (no controller could avoid an obstacle it cannot stop before and may not
/// steer around).
bool drawSite(support::Lcg& rng, Site& site) {
    auto u = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
    safety::FilterParams& p = site.params;
    const int kind = rng.below(4);
    p.mode = kind == 0 ? safety::BarrierMode::Circular : safety::BarrierMode::Elliptical;
    p.relax = false;
    p.c1 = float(u(1, 5));
    p.c2 = float(u(0.5, 3));
    p.aspect = float(u(1.2, 2.5));
    p.nominal.k1 = float(u(0.5, 2));
    p.nominal.k2 = float(u(0.5, 2));
    p.nominal.vDesMps = float(u(0.3, 1.2));
    p.nominal.aMax = float(u(1, 4));
    p.nominal.omegaMax = float(u(0.5, 2));
    site.dtUs = std::uint32_t(u(20000, 200000));
    // Circles are barriers only when inflated; ellipses with or without a static inflation.
    site.in.risk = kind == 0 || rng.below(2) == 0 ? 1.0f : 0.0f;
    site.world = safety::World{};
    const float r0 = float(u(0.1, 0.8));
    const float d0 = kind == 0 ? float(u(0.1, 0.5)) : float(u(0, 0.4));
    (void)site.world.obstacles.push({Vec2f(0, 0), r0, d0});
    const double ga = u(0, 2 * M_PI), gd = u(3, 8);
    site.in.goal = Vec2f(float(gd * std::cos(ga)), float(gd * std::sin(ga)));
    const safety::Obstacle& o0 = site.world.obstacles[0];
    const double reach = (kind == 0 ? r0 : double(p.aspect) * r0) + d0 * site.in.risk;
    reference::State s{};
    bool found = false;
    for (int k = 0; k < 200 && !found; ++k) {
        const double a = u(0, 2 * M_PI), dist = reach * std::sqrt(rng.uniform());
        s = {dist * std::cos(a), dist * std::sin(a), 0.0, u(-M_PI, M_PI)};
        found = ownH1(site, o0, s.x, s.y) < -0.01 && physicalDistance(o0, s.x, s.y) > 0.02;
    }
    if (!found) return false;
    // Up to two more obstacles around the start (their barriers may hold it too).
    const int extra = rng.below(3);
    for (int k = 0; k < extra; ++k) {
        const double a = u(0, 2 * M_PI), dist = u(0.3, 2.5);
        const safety::Obstacle o{Vec2f(float(s.x + dist * std::cos(a)), float(s.y + dist * std::sin(a))),
                                 float(u(0.1, 0.8)), float(u(0, 0.4))};
        if (physicalDistance(o, s.x, s.y) > 0.02 && physicalDistance(o, site.in.goal.x(), site.in.goal.y()) > 0.3) {
            (void)site.world.obstacles.push(o);
        }
    }
    if (physicalDistance(o0, site.in.goal.x(), site.in.goal.y()) < 0.3) return false;
    s.v = rng.below(2) == 0 ? 0.0 : u(0, 1.5 * p.nominal.vDesMps);
    const double dt = site.dtUs * 1e-6;
    const double stop = brakingPath(s.v, dt, p.nominal.aMax);
    for (const safety::Obstacle& o : site.world.obstacles) {
        for (int k = 0; k <= 200; ++k) {
            const double along = stop * k / 200.0;
            if (physicalDistance(o, s.x + along * std::cos(s.th), s.y + along * std::sin(s.th)) < 0.01) return false;
        }
    }
    site.start = s;
    return true;
}

struct Outcome {
    double minInside = 1e9;     ///< distance to any physical radius while inside the own barriers
    double minAfter = 1e9;      ///< the same after leaving them (the paper's filter, unchanged)
    double preApproach = -1e9;  ///< inside, before the fallback engaged: max of d(0) - d(t)
    double approach = -1e9;     ///< inside, after: max of d(engaged) - allowance - d(t)
    double allowance = 0.0;
    bool startedInside = false;
    bool engaged = false;
    bool exited = false;  ///< left every own barrier within the run
};

Outcome run(const Site& site, double seconds, bool print = false) {
    safety::SafetyFilter filter(site.params, earshot::ControlPeriod(site.dtUs));
    safety::FilterInputs in = site.in;
    const double dt = site.dtUs * 1e-6;
    const int m = site.world.obstacles.size();
    reference::State s = site.start;
    Outcome r;
    bool inside = true;
    // Reference distances: at the start, then at the first fallback tick.
    double ref[safety::kMaxObstacles];
    for (int i = 0; i < m; ++i) ref[i] = physicalDistance(site.world.obstacles[i], s.x, s.y);
    auto insideNow = [&](double x, double y) {
        for (const safety::Obstacle& o : site.world.obstacles) {
            if (ownH1(site, o, x, y) < double(safety::kFallbackInsideH1)) return true;
        }
        return false;
    };
    r.startedInside = insideNow(s.x, s.y);
    const int ticks = int(seconds / dt);
    for (int k = 0; k < ticks; ++k) {
        if (std::hypot(s.x - site.in.goal.x(), s.y - site.in.goal.y()) < 0.25) break;
        in.state = UnicycleState{float(s.x), float(s.y), float(s.v), float(s.th)};
        const auto out = support::step(filter, site.world, in);
        REQUIRE(out.status != safety::FilterStatus::InvalidInput);
        if (inside && !insideNow(s.x, s.y)) {
            inside = false;
            r.exited = true;
        }
        if (inside && !r.engaged && out.relaxation == safety::Relaxation::PhysicalFallback) {
            r.engaged = true;
            for (int i = 0; i < m; ++i) ref[i] = physicalDistance(site.world.obstacles[i], s.x, s.y);
            r.allowance = brakingBound(std::fabs(s.v), dt, site.params.nominal.aMax);
        }
        if (print) {
            std::printf("k=%d p=(%.4f, %.4f) v=%.4f th=%.3f u=(%.3f, %.3f) status=%d relaxation=%d inside=%d\n", k, s.x,
                        s.y, s.v, s.th, double(out.u.x()), double(out.u.y()), int(out.status), int(out.relaxation),
                        int(inside));
        }
        // Fine samples between ticks: at most 2 mm of travel apart.
        const double reach = (std::fabs(s.v) + double(site.params.nominal.aMax) * dt) * dt;
        const int sub = std::max(20, int(std::ceil(reach / 0.002)));
        for (int j = 0; j < sub; ++j) {
            s = reference::rk4Step(s, out.u.x(), out.u.y(), dt / sub);
            for (int i = 0; i < m; ++i) {
                const double d = physicalDistance(site.world.obstacles[i], s.x, s.y);
                if (!inside) {
                    r.minAfter = std::min(r.minAfter, d);
                    continue;
                }
                r.minInside = std::min(r.minInside, d);
                if (r.engaged) {
                    r.approach = std::max(r.approach, ref[i] - r.allowance - d);
                } else {
                    r.preApproach = std::max(r.preApproach, ref[i] - d);
                }
            }
        }
    }
    return r;
}

}  // namespace

TEST_CASE("paper-mode fallback: random starts inside the own barrier never approach a physical radius") {
    support::Lcg rng{1234};
    int cases = 0, engaged = 0, exited = 0, attempts = 0, enteredAfter = 0;
    double minInside = 1e9, minAfter = 1e9, preApproach = -1e9, approach = -1e9, dtOfMinAfter = 0.0;
    while (cases < 1000 && attempts < 100000) {
        ++attempts;
        Site site;
        if (!drawSite(rng, site)) continue;
        const Outcome r = run(site, 20.0);
        if (!r.startedInside) continue;
        ++cases;
        engaged += r.engaged ? 1 : 0;
        exited += r.exited ? 1 : 0;
        enteredAfter += r.minAfter < 0.0 ? 1 : 0;
        minInside = std::min(minInside, r.minInside);
        if (r.minAfter < minAfter) {
            minAfter = r.minAfter;
            dtOfMinAfter = site.dtUs * 1e-6;
        }
        preApproach = std::max(preApproach, r.preApproach);
        approach = std::max(approach, r.approach);
        CAPTURE(cases);
        CAPTURE(site.dtUs);
        CAPTURE(site.start.v);
        CHECK(r.minInside > 0.0);
        // Before it engages, the plain QP's command is used only when approachesPhysical() finds no
        // approach beyond 1e-5 m at its samples; the float state the filter sees rounds by ~1e-6 m.
        CHECK(r.preApproach <= 2e-5);
        // After: braking straight from the speed it had is the only approach the rule allows.
        CHECK(r.approach <= 1e-5);
    }
    REQUIRE(cases == 1000);
    std::printf(
        "paper-mode fallback: %d cases (%d draws), engaged in %d, left the barrier in %d; inside: min distance "
        "%.4g m, approach before engaging %.3g m, beyond the allowance after %.3g m; after leaving (the "
        "paper's filter): entered a physical radius in %d, min distance %.3g m (dt %.3f s)\n",
        cases, attempts, engaged, exited, minInside, preApproach, approach, enteredAfter, minAfter, dtOfMinAfter);
}

TEST_CASE("paper-mode fallback: a start beside the obstacle, inside its aspect-2.5 ellipse, on a static site") {
    // The robot stands 0.5 m clear of a 0.5 m obstacle, facing across the goal direction: at rest
    // the barrier row is g_along a >= c1 c2 |h1| with g_along = 0, so the QP is infeasible from
    // the first tick. Dropping the row drove the robot into the physical radius.
    Site site;
    site.params.mode = safety::BarrierMode::Elliptical;
    site.params.aspect = 2.5f;
    site.params.relax = false;
    (void)site.world.obstacles.push({Vec2f(1, 0), 0.5f, 0.0f});
    site.in.goal = Vec2f(6, 0);
    site.start = {0.0, 0.0, 0.0, M_PI / 2};
    const double startDistance = physicalDistance(site.world.obstacles[0], 0.0, 0.0);
    {
        safety::SafetyFilter filter(site.params);
        site.in.state = UnicycleState{0, 0, 0, float(M_PI / 2)};
        const auto first = support::step(filter, site.world, site.in);
        CHECK(first.status == safety::FilterStatus::Infeasible);
        CHECK(first.relaxation == safety::Relaxation::PhysicalFallback);
        CHECK(filter.faults().physicalFallback == 1u);
        CHECK(filter.faults().droppedRows == 0u);
    }
    const Outcome r = run(site, 60.0);
    REQUIRE(r.startedInside);
    CHECK(r.engaged);
    CHECK(r.exited);                             // turned away in place and drove straight out of its ellipse
    CHECK(r.minInside >= startDistance - 1e-6);  // from rest: no approach at all
    CHECK(r.minAfter > 0.0);
    std::printf(
        "paper-mode fallback, aspect-2.5 start: min distance %.4g m inside the ellipse (start %.3g m), "
        "%.4g m after leaving it\n",
        r.minInside, startDistance, r.minAfter);
}
