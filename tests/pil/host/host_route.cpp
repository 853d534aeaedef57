// SPDX-License-Identifier: MIT
// Host side of the route PIL test: the route digests (earshot/testbed/route_digest.hpp) of the
// same sites and episodes the Cortex-M route benchmark prints, compiled natively. The test
// compares the "RP" and "RE" lines of the two runs for bit-for-bit equality.
#include <cstdio>
#include <new>

#include "earshot/testbed/line_buffer.hpp"
#include "earshot/testbed/route_digest.hpp"

namespace {

namespace rd = earshot::routedigest;

earshot::sitefield::Site gSite;
earshot::nav::PlanningMap gMap;
earshot::nav::RoutePlanner gPlanner;
earshot::app::LoopConfig gConfig;
alignas(earshot::app::ControlLoop) unsigned char gLoopStorage[sizeof(earshot::app::ControlLoop)];

void print(earshot::testbed::LineBuffer& line) { (void)std::fputs(line.terminated(), stdout); }

}  // namespace

int main() {
    for (int i = 0; i < rd::kSites; ++i) {
        earshot::testbed::LineBuffer line;
        rd::formatPlan(i, rd::planSite(i, gSite, gMap, gPlanner), line);
        print(line);
    }
    for (int e = 0; e < rd::kEpisodes; ++e) {
        earshot::testbed::LineBuffer line;
        const rd::EpisodeDigest d = rd::runEpisode(
            e, gSite, gConfig,
            [](const earshot::app::LoopConfig& config, earshot::testbed::TrialClock& clock,
               earshot::testbed::UnicyclePlant& plant) -> earshot::app::ControlLoop& {
                return *new (gLoopStorage) earshot::app::ControlLoop(config, clock, clock, plant, plant, nullptr);
            });
        rd::formatEpisode(e, d, line);
        print(line);
    }
    return 0;
}
