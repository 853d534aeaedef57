// SPDX-License-Identifier: MIT
// libFuzzer target: the scenario parser (sim::parseScenario, toml++ underneath) on arbitrary
// text. Property: no crash, no sanitizer report, no exception escaping (libFuzzer reports an
// uncaught exception as a crash); a rejected scenario gives a non-empty one-line error that
// starts with the file name; an accepted one satisfies the documented invariants the simulator
// relies on (positive period and arena, at least one waypoint, finite numbers).
#include <cmath>
#include <string>

#include "fuzz_input.hpp"
#include "sim/scenario.hpp"

namespace {

bool finite(const sim::Point& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::string path = "/fuzz/scenario.toml";
    sim::Scenario scenario;
    std::string error;
    if (!sim::parseScenario(text, path, scenario, error)) {
        fuzz::require(!error.empty());
        fuzz::require(error.rfind(path, 0) == 0);
        fuzz::require(error.find('\n') == std::string::npos);
        return 0;
    }
    fuzz::require(error.empty() || error.find('\n') == std::string::npos);
    fuzz::require(std::isfinite(scenario.controller.dtS) && scenario.controller.dtS > 0.0);
    fuzz::require(std::isfinite(scenario.timeLimitS) && scenario.timeLimitS > 0.0);
    fuzz::require(!scenario.waypoints.empty());
    for (const auto& w : scenario.waypoints) {
        fuzz::require(finite(w));
    }
    for (const auto& o : scenario.obstacles) {
        fuzz::require(finite(o.center) && std::isfinite(o.radiusM) && std::isfinite(o.dBaseM));
    }
    fuzz::require(std::isfinite(scenario.startX) && std::isfinite(scenario.startY));
    return 0;
}
