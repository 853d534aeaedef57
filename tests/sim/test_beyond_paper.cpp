// SPDX-License-Identifier: MIT
// The beyond-paper controllers on the paper's own scenarios (their targets): success >= 99 %,
// zero time inside a physical radius, mean path <= 1.15 x nominal, no wall crossed, and never
// inside the enforced (governed) margin. 1000 trials per scenario in optimised builds; Debug
// and sanitizer builds run 200 of the same trials to keep ctest quick (same assertions).
#include <doctest/doctest.h>

#include "sil_support.hpp"
#include "sim/controllers.hpp"

using siltest::load;
using siltest::study;

namespace {

#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kTrials = 1000;
#else
constexpr int kTrials = 200;
#endif

void checkScenario(const char* name, sim::DetectorKind detector) {
    const sim::Scenario s = load(name);
    const int nominal = sim::findController("nominal");
    const int circularPlus = sim::findController("circular-plus");
    const int ellipticalPlus = sim::findController("elliptical-plus");
    REQUIRE(circularPlus > 0);
    REQUIRE(ellipticalPlus > 0);
    const sim::StudyResult r = study(s, kTrials, 1, 0, detector, 1, 1, {nominal, circularPlus, ellipticalPlus});
    const sim::ControllerSummary nom = sim::summarise(r.controllers[0].trials);
    for (std::size_t c = 1; c < r.controllers.size(); ++c) {
        const sim::ControllerSummary sum = sim::summarise(r.controllers[c].trials);
        const std::string scenarioName(name);
        CAPTURE(scenarioName);
        CAPTURE(c);
        MESSAGE(
            std::string(name) << " " << sim::kControllers[static_cast<std::size_t>(r.controllers[c].controller)].name
                              << ": success " << sum.success << "/" << sum.trials << ", path " << sum.pathLength.mean
                              << " m (nominal " << nom.pathLength.mean << "), min distance " << sum.minDistanceAll.min
                              << ", inflated " << sum.minDistanceInflatedAll.min << ", infeasible "
                              << sum.qpInfeasibleSteps << ", wall contacts " << sum.wallContacts);
        CHECK(sum.success * 100 >= 99 * sum.trials);
        CHECK(sum.trialsWithViolation == 0);
        CHECK(sum.violationTimeAll.max == 0.0);
        CHECK(sum.pathLength.mean <= 1.15 * nom.pathLength.mean);
        CHECK(sum.wallContacts == 0);
        CHECK(sum.qpInfeasibleSteps == 0);
        // Governed inflation: never inside the margin the filter enforced.
        CHECK(sum.minDistanceInflatedAll.min >= -s.metrics.violationToleranceM);
    }
}

}  // namespace

TEST_CASE("beyond-paper controllers on paper-s1: >= 99 % success, no violation, short paths") {
    checkScenario("paper-s1.toml", sim::DetectorKind::Paper);
}

TEST_CASE("beyond-paper controllers on paper-s2 with audio: >= 99 % success, no violation, short paths") {
    checkScenario("paper-s2.toml", sim::DetectorKind::Paper);
}
