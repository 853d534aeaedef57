// SPDX-License-Identifier: MIT
#pragma once
// Deterministic walled sites for the route benchmarks: a 5-12 m room with its four walls, two
// interior walls that span it with one doorway each (8 walls in all), and up to 16 obstacles of
// radius 0.1-0.8 m, some of them in clusters; start and goal are clear of every full margin.
// Shared by the Cortex-M route benchmark (hal/mps2/src/main_bench_route.cpp) and its host twin
// test, so both plan over the same sites. Pure and allocation-free (integer LCG, float + * only).
#include <cstdint>

#include "earshot/app/loop_config.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/math/types.hpp"
#include "earshot/nav/planning_map.hpp"
#include "earshot/safety/world.hpp"
#include "earshot/testbed/obstacle_field.hpp"

namespace earshot::sitefield {

inline constexpr float kWallClearanceM = 0.15f;  ///< the "-plus" controllers' wall clearance
inline constexpr float kPointClearM = 0.3f;      ///< start and goal outside margins + walls by this
inline constexpr int kMaxAttempts = 200;

struct Site {
    float widthM = 10.0f;
    float heightM = 10.0f;
    UnicycleState start{};
    Vec2f goal = Vec2f::Zero();
    safety::World world;
};

[[nodiscard]] inline bool pointClear(const Site& s, const Vec2f& p) {
    for (const safety::Obstacle& o : s.world.obstacles) {
        const float keep = o.radiusM + o.dBaseM + kPointClearM;
        if (benchfield::squaredDistance(p, o.center) < keep * keep) return false;
    }
    for (const safety::Wall& w : s.world.walls) {
        if (nav::pointSegmentDistance(p, w.a, w.b) < w.clearanceM + kPointClearM) return false;
    }
    return true;
}

/// Site `index` with `obstacles` obstacles (clamped to [0, kMaxObstacles]). Interior walls run
/// across x at one third and two thirds of the room, each with a 0.8-2 m doorway at a random
/// height. Start and goal are drawn in the first and last third when possible (so the route
/// passes both doorways), else anywhere clear.
inline void makeSite(std::uint32_t index, int obstacles, Site& s) {
    benchfield::Lcg rng(index * 7919u + 17u);
    s.widthM = 5.0f + 7.0f * rng.next01();
    s.heightM = 5.0f + 7.0f * rng.next01();
    const float w = s.widthM;
    const float h = s.heightM;
    s.world.walls.clear();
    s.world.obstacles.clear();
    (void)s.world.walls.push(safety::Wall{Vec2f(0, 0), Vec2f(w, 0), kWallClearanceM});
    (void)s.world.walls.push(safety::Wall{Vec2f(w, 0), Vec2f(w, h), kWallClearanceM});
    (void)s.world.walls.push(safety::Wall{Vec2f(w, h), Vec2f(0, h), kWallClearanceM});
    (void)s.world.walls.push(safety::Wall{Vec2f(0, h), Vec2f(0, 0), kWallClearanceM});
    for (int k = 1; k <= 2; ++k) {
        const float x = w * static_cast<float>(k) / 3.0f;
        const float door = 0.8f + 1.2f * rng.next01();
        const float y0 = 0.3f + (h - door - 0.6f) * rng.next01();
        (void)s.world.walls.push(safety::Wall{Vec2f(x, 0), Vec2f(x, y0), kWallClearanceM});
        (void)s.world.walls.push(safety::Wall{Vec2f(x, y0 + door), Vec2f(x, h), kWallClearanceM});
    }
    const int m = obstacles < 0 ? 0 : (obstacles > safety::kMaxObstacles ? safety::kMaxObstacles : obstacles);
    for (int i = 0; i < m; ++i) {
        safety::Obstacle o;
        o.radiusM = 0.1f + 0.7f * rng.next01();
        o.dBaseM = 0.3f * rng.next01();
        if (i > 0 && rng.next01() < 0.4f) {
            // A cluster: next to an earlier obstacle, leaving a gap of -0.3 to 0.5 m.
            const safety::Obstacle& p = s.world.obstacles[static_cast<int>(rng.next01() * static_cast<float>(i))];
            const math::SinCos dir = math::sinCos(math::kTwoPi * rng.next01());
            const float d = p.radiusM + p.dBaseM + o.radiusM + o.dBaseM - 0.3f + 0.8f * rng.next01();
            o.center = p.center + Vec2f(dir.cos, dir.sin) * d;
        } else {
            // One draw per statement: the order of a call's arguments is unspecified (and does
            // differ between compilers), which would give the host and the MCU other sites.
            const float x = w * rng.next01();
            const float y = h * rng.next01();
            o.center = Vec2f(x, y);
        }
        (void)s.world.obstacles.push(o);
    }
    auto draw = [&](float x0, float x1, Vec2f& p) {
        for (int a = 0; a < kMaxAttempts; ++a) {
            const float x = x0 + (x1 - x0) * rng.next01();
            const float y = 0.5f + (h - 1.0f) * rng.next01();
            p = Vec2f(x, y);
            if (pointClear(s, p)) return true;
        }
        return false;
    };
    Vec2f start;
    if (!draw(0.5f, w / 3.0f - 0.5f, start)) (void)draw(0.5f, w - 0.5f, start);
    if (!draw(2.0f * w / 3.0f + 0.5f, w - 0.5f, s.goal)) (void)draw(0.5f, w - 0.5f, s.goal);
    s.start = UnicycleState{start.x(), start.y(), 0.0f, math::kTwoPi * rng.next01() - math::kPi};
}

/// The "-plus" loop configuration for a site at a 100 ms period (the sim's
/// circular-plus/elliptical-plus with the paper's gains).
inline void plusConfig(const Site& s, safety::BarrierMode mode, app::LoopConfig& config) {
    config = app::LoopConfig{};
    config.period = ControlPeriod(100000u);
    config.filter.mode = mode;
    config.filter.relax = true;
    config.filter.goalClearanceM = 0.25f;
    config.filter.holdMarginM = 0.003f;
    config.filter.majorCapM = 0.1f;
    config.filter.nominal.law = control::NominalLaw::Scheduled;
    config.governInflation = true;
    config.resolveDeadlocks = true;
    config.planRoutes = true;
    for (const safety::Obstacle& o : s.world.obstacles) (void)config.obstacles.push(o);
    config.walls = s.world.walls;
    (void)config.waypoints.push(s.goal);
    config.odometry.maxAgeUs = 200000u;
}

}  // namespace earshot::sitefield
