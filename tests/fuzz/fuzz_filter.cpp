// SPDX-License-Identifier: MIT
// libFuzzer target: SafetyFilter::step with arbitrary floats in every input field. Property:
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
    safety::SafetyFilter filter(params);
    safety::InflationGovernor governor;
    safety::FilterInputs in;
    for (int tick = 0; tick < 3; ++tick) {
        in.state = UnicycleState{bytes.take<float>(), bytes.take<float>(), bytes.take<float>(), bytes.take<float>()};
        in.goal = Vec2f(bytes.take<float>(), bytes.take<float>());
        in.mode = static_cast<safety::BarrierMode>(bytes.take<std::uint8_t>() % 4);  // 3 is invalid
        in.obstacleCount = static_cast<int>(bytes.take<std::uint8_t>() % 20) - 1;
        in.wallCount = static_cast<int>(bytes.take<std::uint8_t>() % 20) - 1;
        in.risk = bytes.take<float>();
        in.riskRate = bytes.take<float>();
        in.steerOverride = (bytes.take<std::uint8_t>() & 1u) != 0;
        in.steerTarget = Vec2f(bytes.take<float>(), bytes.take<float>());
        for (auto& o : in.obstacles) {
            o = {Vec2f(bytes.take<float>(), bytes.take<float>()), bytes.take<float>(), bytes.take<float>()};
        }
        for (auto& w : in.walls) {
            w = {Vec2f(bytes.take<float>(), bytes.take<float>()), Vec2f(bytes.take<float>(), bytes.take<float>()),
                 bytes.take<float>()};
        }
        if (tick == 2) {
            const auto cmd = governor.update(bytes.take<float>(), in, filter);
            fuzz::require(std::isfinite(cmd.risk) && cmd.risk >= 0.0f && cmd.risk <= 1.0f);
            fuzz::require(std::isfinite(cmd.riskRate));
        }
        const safety::FilterOutputs out = filter.step(in);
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
