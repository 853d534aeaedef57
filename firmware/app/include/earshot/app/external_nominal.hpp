// SPDX-License-Identifier: MIT
#pragma once
// The nominal stage of a tick when the command comes from outside (a planner's cmd_vel through
// hal::CommandSource) instead of the waypoint tracker. It turns the velocity command (v, omega)
// into the filter's (a, omega) and brakes when the command is missing, stale or unusable.
// Bounded, no heap.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "hal/command_source.hpp"
#include "hal/status.hpp"

namespace earshot::app {

struct ExternalCommandLimits {
    std::uint32_t maxAgeUs = 250000;  ///< an older command is stale: brake
    float vMaxMps = 1.0f;             ///< forward speeds above are clamped (and counted)
    float vReverseMaxMps = 0.0f;      ///< reverse speeds beyond -this are clamped (0: no reversing)
    /// The speed command is followed with a = (v_cmd - v) / tau, tau = max(this, dt): 0 reaches
    /// the commanded speed within one period when aMax allows (docs/robot.md).
    float speedTimeConstantS = 0.0f;
};

/// Counted external-command faults (saturating). Every one but `clamped` brakes the tick.
struct ExternalCommandFaults {
    std::uint32_t notReady = 0;  ///< no command yet
    std::uint32_t stale = 0;     ///< the newest command is older than maxAgeUs
    std::uint32_t invalid = 0;   ///< flagged invalid by the source, or not finite
    std::uint32_t error = 0;     ///< read failed
    std::uint32_t clamped = 0;   ///< v or omega beyond the limits: used clamped, not braked
};

/// What the stage gives the filter this tick.
struct ExternalNominalCommand {
    Vec2f uNom = Vec2f::Zero();  ///< (a, omega) the filter stays closest to
    bool usable = false;         ///< false: uNom is the braking command (a fault was counted)
};

class ExternalNominal {
public:
    /// aMax [m/s^2] and omegaMax [rad/s] are the filter's box; dtS the control period.
    ExternalNominal(const ExternalCommandLimits& limits, float aMax, float omegaMax, float dtS);

    /// This tick's nominal command from the read (`status`, `command`) at time nowUs and the
    /// robot's speed vMps (from usable odometry). Usable: a_nom = clamp((v_ref - v) / tau,
    /// +-aMax) with v_ref the command's speed clamped to [-vReverseMax, vMax], and
    /// omega_nom = clamp(omega, +-omegaMax). Otherwise the braking command (a = clamp(-v / dt),
    /// omega = 0), which the filter still guards.
    ExternalNominalCommand update(hal::Status status, const hal::VelocityCommand& command, float vMps,
                                  std::uint64_t nowUs);

    [[nodiscard]] const ExternalCommandFaults& faults() const { return faults_; }
    /// True when the last update() braked for a missing or unusable command.
    [[nodiscard]] bool braking() const { return braking_; }

private:
    bool usableCommand(hal::Status status, const hal::VelocityCommand& command, std::uint64_t nowUs);

    ExternalCommandLimits limits_;
    float aMax_;
    float omegaMax_;
    float dtS_;
    ExternalCommandFaults faults_{};
    bool braking_ = true;
};

}  // namespace earshot::app
