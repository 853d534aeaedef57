// SPDX-License-Identifier: MIT
#pragma once
// What the route layer computes on the walled sites (site_field.hpp), reduced to integers and
// float bit patterns, so that the Cortex-M build and the host build of the same code can be
// compared bit for bit (the route PIL test, tests/pil). Pure: no I/O, no clock.
#include <cstdint>
#include <cstring>

#include "earshot/app/control_loop.hpp"
#include "earshot/nav/planning_map.hpp"
#include "earshot/nav/route_planner.hpp"
#include "earshot/testbed/line_buffer.hpp"
#include "earshot/testbed/site_field.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"

namespace earshot::routedigest {

inline constexpr int kSites = 40;          ///< plans compared
inline constexpr int kEpisodes = 4;        ///< closed-loop "-plus" episodes compared
inline constexpr int kEpisodeTicks = 250;  ///< 25 s at 10 Hz each
inline constexpr std::uint64_t kPeriodUs = 100000u;

[[nodiscard]] inline std::uint32_t bitsOf(float x) {
    std::uint32_t b = 0;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

struct PlanDigest {
    std::uint32_t status = 0;
    std::uint32_t points = 0;
    std::uint32_t lengthBits = 0;
    std::uint32_t lastXBits = 0;  ///< the last route point (the goal when found)
    std::uint32_t lastYBits = 0;
};

/// Site `index` with 16 obstacles and 8 walls, planned to completion.
inline PlanDigest planSite(int index, sitefield::Site& site, nav::PlanningMap& map, nav::RoutePlanner& planner) {
    sitefield::makeSite(static_cast<std::uint32_t>(index), safety::kMaxObstacles, site);
    PlanDigest d;
    nav::MapParams params;
    if (map.build(site.world, site.start.position(), site.goal, params) != nav::MapStatus::Ok) {
        return d;
    }
    nav::PlanStatus status = planner.begin(map);
    while (status == nav::PlanStatus::Searching) {
        status = planner.step(1000);
    }
    d.status = static_cast<std::uint32_t>(status);
    const nav::Route& route = planner.route();
    d.points = static_cast<std::uint32_t>(route.points.size());
    d.lengthBits = bitsOf(route.lengthM);
    if (route.points.size() > 0) {
        d.lastXBits = bitsOf(route.points[route.points.size() - 1].x());
        d.lastYBits = bitsOf(route.points[route.points.size() - 1].y());
    }
    return d;
}

struct EpisodeDigest {
    std::uint32_t ticks = 0;
    std::uint32_t outcome = 0;  ///< app::TickOutcome of the last tick
    std::uint32_t routeStatus = 0;
    std::uint32_t xBits = 0;
    std::uint32_t yBits = 0;
    std::uint32_t vBits = 0;
    std::uint32_t thetaBits = 0;
};

/// Episode `index`: the "-plus" loop (elliptical for even, circular for odd) on site `index`,
/// with the loop benchmark's jackhammer window as the risk; `loop` is built in `storage` by the
/// caller-supplied emplace (board or host) and driven here.
template <class Emplace>
inline EpisodeDigest runEpisode(int index, sitefield::Site& site, app::LoopConfig& config, Emplace&& emplace) {
    sitefield::makeSite(static_cast<std::uint32_t>(index), safety::kMaxObstacles, site);
    sitefield::plusConfig(site, index % 2 == 0 ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular,
                          config);
    testbed::TrialClock clock;
    testbed::UnicyclePlant plant(site.start, 0.1f);
    app::ControlLoop& loop = emplace(config, clock, plant);
    EpisodeDigest d;
    for (int tick = 0; tick < kEpisodeTicks; ++tick) {
        clock.set(static_cast<std::uint64_t>(tick) * kPeriodUs);
        const float risk = (tick >= 31 && tick < 92) ? 1.0f : 0.0f;
        const app::TickOutcome outcome = loop.tick(app::RiskSample{risk, false});
        d.ticks = static_cast<std::uint32_t>(tick + 1);
        d.outcome = static_cast<std::uint32_t>(outcome);
        if (outcome == app::TickOutcome::GoalReached) break;
        plant.advance(static_cast<std::uint64_t>(tick + 1) * kPeriodUs);
    }
    d.routeStatus = static_cast<std::uint32_t>(loop.routeStage().status());
    d.xBits = bitsOf(plant.state().x);
    d.yBits = bitsOf(plant.state().y);
    d.vBits = bitsOf(plant.state().v);
    d.thetaBits = bitsOf(plant.state().theta);
    return d;
}

/// "RP site status points length lastX lastY" (floats as IEEE bits in hex).
inline void formatPlan(int index, const PlanDigest& d, testbed::LineBuffer& line) {
    line.text("RP ")
        .u32(static_cast<std::uint32_t>(index))
        .text(" ")
        .u32(d.status)
        .text(" ")
        .u32(d.points)
        .text(" ")
        .hex32(d.lengthBits)
        .text(" ")
        .hex32(d.lastXBits)
        .text(" ")
        .hex32(d.lastYBits);
}

/// "RE episode ticks outcome routeStatus x y v theta" (floats as IEEE bits in hex).
inline void formatEpisode(int index, const EpisodeDigest& d, testbed::LineBuffer& line) {
    line.text("RE ")
        .u32(static_cast<std::uint32_t>(index))
        .text(" ")
        .u32(d.ticks)
        .text(" ")
        .u32(d.outcome)
        .text(" ")
        .u32(d.routeStatus)
        .text(" ")
        .hex32(d.xBits)
        .text(" ")
        .hex32(d.yBits)
        .text(" ")
        .hex32(d.vBits)
        .text(" ")
        .hex32(d.thetaBits);
}

}  // namespace earshot::routedigest
