// SPDX-License-Identifier: MIT
#pragma once
// Closed-loop episodes of the on-target plant for the benchmark firmwares: the loop in static
// storage, the command applied to the plant, and a whole episode of counted control ticks.
#include <cstdint>
#include <new>

#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/testbed/trial_clock.hpp"
#include "earshot/testbed/unicycle_plant.hpp"

namespace earshot::mps2 {

/// The benchmarks' control period: 100 ms.
inline constexpr std::uint64_t kBenchPeriodUs = 100000u;

/// One ControlLoop at a time in static storage (2 KB: too big for the 4 KiB stack budget),
/// rebuilt per episode. ControlLoop has a trivial destructor, so reusing the storage is fine.
class LoopSlot {
public:
    app::ControlLoop& emplace(const app::LoopConfig& config, testbed::TrialClock& clock,
                              testbed::UnicyclePlant& plant) {
        return *new (storage_) app::ControlLoop(config, clock, clock, plant, plant, nullptr);
    }

private:
    alignas(app::ControlLoop) unsigned char storage_[sizeof(app::ControlLoop)];
};

/// Whether the filter changed the nominal command.
[[nodiscard]] inline bool filterActive(const Vec2f& u, const Vec2f& uNom) {
    return u.x() != uNom.x() || u.y() != uNom.y();
}

/// Writes the command u = (a, omega) to the plant and integrates it up to tick + 1.
inline void drivePlant(testbed::UnicyclePlant& plant, const Vec2f& u, float velocityMps, int tick) {
    hal::ActuatorCommand cmd;
    cmd.accelMps2 = u.x();
    cmd.omegaRadps = u.y();
    cmd.velocityMps = velocityMps;
    (void)plant.write(cmd);
    plant.advance(static_cast<std::uint64_t>(tick + 1) * kBenchPeriodUs);
}

/// Up to `ticks` whole control ticks of `loop` (tick k at k * 100 ms, risk(k)), closed through
/// `plant`, each counted: onTick(instructions, outcome, loop.lastOutputs()) returns false to end
/// the episode before the plant moves on.
template <class Risk, class OnTick>
void runTickEpisode(app::ControlLoop& loop, testbed::TrialClock& clock, testbed::UnicyclePlant& plant, int ticks,
                    InstructionCounter& counter, Risk&& risk, OnTick&& onTick) {
    for (int tick = 0; tick < ticks; ++tick) {
        clock.set(static_cast<std::uint64_t>(tick) * kBenchPeriodUs);
        app::TickOutcome outcome = app::TickOutcome::Filtered;
        const std::uint32_t insns = countInstructions(counter, [&] {
            outcome = loop.tick(app::RiskSample{risk(tick), false});
        });
        if (!onTick(insns, outcome, loop.lastOutputs())) {
            return;
        }
        plant.advance(static_cast<std::uint64_t>(tick + 1) * kBenchPeriodUs);
    }
}

}  // namespace earshot::mps2
