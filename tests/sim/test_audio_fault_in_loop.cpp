// SPDX-License-Identifier: MIT
// The audio fault flag reaches the loop in the simulator: a tick whose audio path is faulted is
// enforced as full risk (z = 1) and counted, exactly as if z = 1 had been heard.
#include <doctest/doctest.h>

#include <cstdint>
#include <vector>

#include "sil_support.hpp"
#include "sim/controllers.hpp"
#include "sim/trial.hpp"

namespace {

struct Runs {
    sim::TrialMetrics faulted;  ///< z = 0 throughout, audio faulted on [from, to)
    sim::TrialMetrics heard;    ///< z = 1 on [from, to), never faulted
    sim::TrialMetrics quiet;    ///< z = 0, never faulted
};

Runs runThree(const sim::Scenario& s, const sim::ControllerSpec& controller, int from, int to) {
    const std::size_t n = static_cast<std::size_t>(sim::tickBudget(s)) + 1;
    std::vector<float> zero(n, 0.0f);
    std::vector<float> on(n, 0.0f);
    std::vector<std::uint8_t> fault(n, 0);
    for (int k = from; k < to; ++k) {
        on[static_cast<std::size_t>(k)] = 1.0f;
        fault[static_cast<std::size_t>(k)] = 1;
    }
    Runs r;
    r.faulted = sim::runTrial(s, s.obstacles, controller, zero, fault, nullptr);
    r.heard = sim::runTrial(s, s.obstacles, controller, on, {}, nullptr);
    r.quiet = sim::runTrial(s, s.obstacles, controller, zero, {}, nullptr);
    return r;
}

}  // namespace

TEST_CASE("a faulted audio path is enforced as full risk and counted, for every barrier controller") {
    sim::Scenario s = siltest::load("paper-s2.toml");
    s.perturbationFactor = 0.0;
    // The robot reaches the obstacles around t = 6-15 s: a fault there changes the path.
    const int from = 40;
    const int to = 120;
    for (const sim::ControllerSpec& controller : sim::kControllers) {
        if (controller.mode == earshot::safety::BarrierMode::Nominal) {
            continue;
        }
        CAPTURE(controller.name);
        const Runs r = runThree(s, controller, from, to);
        CHECK(r.faulted.audioFaultTicks == static_cast<std::uint32_t>(to - from));
        CHECK(r.heard.audioFaultTicks == 0);
        // Same enforced risk, same trajectory: the flag acted as z = 1 on exactly those ticks.
        CHECK(r.faulted.pathLengthM == r.heard.pathLengthM);
        CHECK(r.faulted.completionTimeS == r.heard.completionTimeS);
        CHECK(r.faulted.minSignedDistanceM == r.heard.minSignedDistanceM);
        // ...which is not what z = 0 does (else this test could not tell a dropped flag).
        CHECK(r.faulted.pathLengthM != r.quiet.pathLengthM);
    }
}
