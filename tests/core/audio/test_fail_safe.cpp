// SPDX-License-Identifier: MIT
// FailSafe against a direct two-counter model of its contract: ON after timeoutHops fault hops
// in a row, OFF after recoverHops clean hops in a row, every fault hop counted.
#include <doctest/doctest.h>

#include <cstdint>

#include "earshot/audio/fail_safe.hpp"
#include "lcg.hpp"

namespace {
using support::Lcg;
struct CounterModel {
    int timeout;
    int recover;
    int faultRun = 0;
    int cleanRun = 0;
    bool active = false;
    std::uint32_t faults = 0;
    bool step(bool fault) {
        if (fault) {
            ++faults;
            cleanRun = 0;
            faultRun = faultRun < timeout ? faultRun + 1 : faultRun;
            active = active || faultRun >= timeout;
        } else {
            faultRun = 0;
            if (active && ++cleanRun >= recover) {
                active = false;
                cleanRun = 0;
            }
        }
        return active;
    }
};
}  // namespace

TEST_CASE("FailSafe: latches ON after the timeout and lets go after the recovery") {
    earshot::audio::FailSafe fs;
    fs.configure(3, 2);
    CHECK_FALSE(fs.step(true));
    CHECK_FALSE(fs.step(true));
    CHECK(fs.step(true));
    CHECK(fs.step(false));
    CHECK(fs.step(true));  // a fault restarts the recovery
    CHECK(fs.step(false));
    CHECK_FALSE(fs.step(false));
    CHECK(fs.faults() == 4);
    fs.reset();
    CHECK_FALSE(fs.active());
    CHECK(fs.faults() == 0);
}

TEST_CASE("FailSafe: random fault patterns match the counter model") {
    Lcg rng{7};
    for (int trial = 0; trial < 400; ++trial) {
        const int timeout = rng.below(8) - 1;  // includes 0 and -1 (clamped to 1)
        const int recover = rng.below(8) - 1;
        earshot::audio::FailSafe fs;
        fs.configure(timeout, recover);
        CounterModel model{timeout < 1 ? 1 : timeout, recover < 1 ? 1 : recover};
        const int faultPercent = rng.below(101);
        for (int hop = 0; hop < 300; ++hop) {
            const bool fault = rng.below(100) < faultPercent;
            REQUIRE(fs.step(fault) == model.step(fault));
            REQUIRE(fs.active() == model.active);
            REQUIRE(fs.faults() == model.faults);
        }
    }
}
