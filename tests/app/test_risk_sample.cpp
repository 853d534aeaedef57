// SPDX-License-Identifier: MIT
// enforceableRisk: the risk stage of a tick. A faulted audio path or a z that is not a number in
// [0, 1] is enforced as z = 1 (assume the hazard) and counted by kind.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>

#include "earshot/app/risk_sample.hpp"

namespace app = earshot::app;

TEST_CASE("enforceableRisk passes a healthy z in [0, 1] through unchanged and counts nothing") {
    app::RiskFaults faults;
    for (const float z : {0.0f, 1.0f, 0.5f, 1e-30f, std::nextafter(1.0f, 0.0f), -0.0f}) {
        CAPTURE(z);
        CHECK(app::enforceableRisk(app::RiskSample{z, false}, faults) == z);
    }
    CHECK(faults.audioFault == 0u);
    CHECK(faults.riskInvalid == 0u);
}

TEST_CASE("enforceableRisk: a faulted sample is z = 1 whatever z says, counted as an audio fault") {
    app::RiskFaults faults;
    CHECK(app::enforceableRisk(app::RiskSample{0.0f, true}, faults) == 1.0f);
    CHECK(app::enforceableRisk(app::RiskSample{0.3f, true}, faults) == 1.0f);
    CHECK(app::enforceableRisk(app::RiskSample{1.0f, true}, faults) == 1.0f);
    CHECK(faults.audioFault == 3u);
    CHECK(faults.riskInvalid == 0u);
    // A faulted sample with a garbage z is one audio fault: z was replaced before the range check.
    CHECK(app::enforceableRisk(app::RiskSample{NAN, true}, faults) == 1.0f);
    CHECK(faults.audioFault == 4u);
    CHECK(faults.riskInvalid == 0u);
}

TEST_CASE("enforceableRisk: NaN, infinite or out-of-range z is z = 1, counted as invalid risk") {
    app::RiskFaults faults;
    const float bad[] = {
        NAN, INFINITY, -INFINITY, 1.5f, -0.1f, std::nextafter(1.0f, 2.0f), -std::numeric_limits<float>::denorm_min(),
        2.0f};
    std::uint32_t n = 0;
    for (const float z : bad) {
        CAPTURE(z);
        CHECK(app::enforceableRisk(app::RiskSample{z, false}, faults) == 1.0f);
        ++n;
        CHECK(faults.riskInvalid == n);
    }
    CHECK(faults.audioFault == 0u);
}

TEST_CASE("enforceableRisk: the counters saturate") {
    app::RiskFaults faults;
    faults.audioFault = UINT32_MAX;
    faults.riskInvalid = UINT32_MAX;
    CHECK(app::enforceableRisk(app::RiskSample{0.0f, true}, faults) == 1.0f);
    CHECK(app::enforceableRisk(app::RiskSample{NAN, false}, faults) == 1.0f);
    CHECK(faults.audioFault == UINT32_MAX);
    CHECK(faults.riskInvalid == UINT32_MAX);
}
