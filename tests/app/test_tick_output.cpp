// SPDX-License-Identifier: MIT
// The last stage of a tick: the drive command and the telemetry record built from the filter's
// outputs, field by field.
#include <doctest/doctest.h>

#include <cstdint>

#include "earshot/app/tick_output.hpp"

namespace app = earshot::app;
namespace safety = earshot::safety;
using earshot::Vec2f;

namespace {

safety::FilterOutputs sampleOutputs(int barriers) {
    safety::FilterOutputs out;
    out.u = Vec2f(-1.25f, 0.375f);
    out.uNom = Vec2f(0.5f, -0.75f);
    out.status = safety::FilterStatus::Infeasible;
    out.vCommandMps = 0.4375f;
    for (int i = 0; i < barriers; ++i) {
        safety::BarrierReport b;
        b.h1 = 0.5f + float(i);
        b.h2 = -0.25f * float(i);
        b.lgH2 = Vec2f(float(i), -2.0f * float(i));
        b.rhs = 3.0f - float(i);
        b.semiMajorM = 9.0f;  // not part of the record
        REQUIRE(out.barriers.push(b));
    }
    return out;
}

}  // namespace

TEST_CASE("actuatorCommand: a, omega and the velocity command of the outputs, stamped with the tick time") {
    const safety::FilterOutputs out = sampleOutputs(2);
    const hal::ActuatorCommand c = app::actuatorCommand(out, 123456789012ull);
    CHECK(c.accelMps2 == out.u.x());
    CHECK(c.omegaRadps == out.u.y());
    CHECK(c.velocityMps == out.vCommandMps);
    CHECK(c.timestampUs == 123456789012ull);
    const hal::ActuatorCommand braked = app::actuatorCommand(safety::FilterOutputs{}, 0);
    CHECK(braked.accelMps2 == 0.0f);
    CHECK(braked.omegaRadps == 0.0f);
    CHECK(braked.velocityMps == 0.0f);
    CHECK(braked.timestampUs == 0u);
}

TEST_CASE("describeOutputs: command, status and every obstacle barrier's CBF terms, the caller's fields kept") {
    for (const int n : {0, 1, 5, safety::kMaxObstacles}) {
        CAPTURE(n);
        const safety::FilterOutputs out = sampleOutputs(n);
        hal::TelemetryRecord r;
        r.timeUs = 42;
        r.tick = 7;
        r.state = earshot::UnicycleState{1, 2, 3, 4};
        r.risk = 0.25f;
        r.waypointIndex = 3;
        app::describeOutputs(out, r);
        CHECK(r.u == out.u);
        CHECK(r.uNom == out.uNom);
        CHECK(r.filterStatus == static_cast<std::uint8_t>(safety::FilterStatus::Infeasible));
        CHECK(r.barrierCount == n);
        for (int i = 0; i < n; ++i) {
            const auto& want = out.barriers[i];
            const auto& got = r.barriers[static_cast<unsigned>(i)];
            CHECK(got.h1 == want.h1);
            CHECK(got.h2 == want.h2);
            CHECK(got.lgH2 == want.lgH2);
            CHECK(got.rhs == want.rhs);
        }
        CHECK(r.timeUs == 42u);
        CHECK(r.tick == 7u);
        CHECK(r.state.x == 1.0f);
        CHECK(r.state.theta == 4.0f);
        CHECK(r.risk == 0.25f);
        CHECK(r.waypointIndex == 3);
    }
}

TEST_CASE("describeOutputs: status codes are the filter's enum values (0: ok)") {
    hal::TelemetryRecord r;
    safety::FilterOutputs out;
    out.status = safety::FilterStatus::Ok;
    app::describeOutputs(out, r);
    CHECK(r.filterStatus == 0u);
    out.status = safety::FilterStatus::InvalidInput;
    app::describeOutputs(out, r);
    CHECK(r.filterStatus == 2u);
    // Walls are not telemetry barriers: only the obstacle barriers are counted.
    REQUIRE(out.walls.push(safety::BarrierReport{}));
    app::describeOutputs(out, r);
    CHECK(r.barrierCount == 0);
}
