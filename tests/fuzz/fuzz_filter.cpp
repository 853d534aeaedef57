// SPDX-License-Identifier: MIT
// libFuzzer target: SafetyFilter::step with arbitrary floats in every World and input field and an
// arbitrary (also invalid) barrier mode; obstacle and wall counts from 0 to past the capacity
// (the World's Vector clamps them). Property:
// the filter always returns a finite command within the input bounds, or reports a fault
// (InvalidInput) together with a finite braking command.
#include <cmath>

#include "earshot/safety/inflation_governor.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "fuzz_input.hpp"

using earshot::UnicycleState;
using earshot::Vec2f;
namespace safety = earshot::safety;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Bytes bytes(data, size);
    safety::FilterParams params;
    params.relax = (bytes.take<std::uint8_t>() & 1u) != 0;
    safety::InflationGovernor governor;
    safety::World world;
    safety::FilterInputs in;
    safety::FilterOutputs out;
    safety::FilterOutputs scratch;
    for (int tick = 0; tick < 3; ++tick) {
        in.state = UnicycleState{bytes.take<float>(), bytes.take<float>(), bytes.take<float>(), bytes.take<float>()};
        in.goal = Vec2f(bytes.take<float>(), bytes.take<float>());
        // The mode is a filter parameter; the filter holds nothing else across ticks but its
        // fault counters, so a filter per tick fuzzes the mode tick by tick.
        params.mode = static_cast<safety::BarrierMode>(bytes.take<std::uint8_t>() % 4);  // 3 is invalid
        safety::SafetyFilter filter(params);
        world.obstacles.resize(static_cast<int>(bytes.take<std::uint8_t>() % 20) - 1);
        world.walls.resize(static_cast<int>(bytes.take<std::uint8_t>() % 20) - 1);
        fuzz::require(world.obstacles.size() >= 0 && world.obstacles.size() <= safety::kMaxObstacles);
        fuzz::require(world.walls.size() >= 0 && world.walls.size() <= safety::kMaxWalls);
        in.risk = bytes.take<float>();
        in.riskRate = bytes.take<float>();
        const std::uint8_t flags = bytes.take<std::uint8_t>();
        in.steerOverride = (flags & 1u) != 0;
        in.steerTarget = Vec2f(bytes.take<float>(), bytes.take<float>());
        // An external planner's (a, omega), any floats: the same bytes as the steering target.
        in.externalNominal = (flags & 2u) != 0;
        in.nominal = in.steerTarget;
        // Every slot of the capacity: the ones beyond the size are what a later resize exposes.
        for (int i = 0; i < safety::kMaxObstacles; ++i) {
            world.obstacles[i] = {Vec2f(bytes.take<float>(), bytes.take<float>()), bytes.take<float>(),
                                  bytes.take<float>()};
        }
        for (int i = 0; i < safety::kMaxWalls; ++i) {
            safety::Wall& w = world.walls[i];
            w = {Vec2f(bytes.take<float>(), bytes.take<float>()), Vec2f(bytes.take<float>(), bytes.take<float>()),
                 bytes.take<float>()};
        }
        if (tick == 2) {
            const auto cmd = governor.update(bytes.take<float>(), world, in, filter, scratch);
            fuzz::require(std::isfinite(cmd.risk) && cmd.risk >= 0.0f && cmd.risk <= 1.0f);
            fuzz::require(std::isfinite(cmd.riskRate));
        }
        filter.step(world, in, out);
        fuzz::require(out.barriers.size() == world.obstacles.size() ||
                      out.status == safety::FilterStatus::InvalidInput);
        fuzz::require(std::isfinite(out.u.x()) && std::isfinite(out.u.y()));
        fuzz::require(std::fabs(out.u.x()) <= params.nominal.aMax && std::fabs(out.u.y()) <= params.nominal.omegaMax);
        if (out.status != safety::FilterStatus::InvalidInput) {
            fuzz::require(std::isfinite(out.vCommandMps));
        } else {
            fuzz::require(out.u.y() == 0.0f && out.vCommandMps == 0.0f);
        }
    }
    return 0;
}
