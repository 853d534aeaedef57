// SPDX-License-Identifier: MIT
#pragma once
// Command port: a velocity command (v, omega) from outside the loop, e.g. a planner's cmd_vel.
// The loop filters it instead of the waypoint tracker's command (LoopConfig::nominal).
#include <cstdint>

#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

/// One external velocity command. Frame: the robot's body, v forward [m/s], omega yaw rate
/// counter-clockwise [rad/s].
struct VelocityCommand {
    float vMps = 0.0f;
    float omegaRadps = 0.0f;
    std::uint64_t timestampUs = 0;  ///< when the command arrived (Clock time base)
    bool valid = false;             ///< the source's own health flag
};

class CommandSource : public Port {
public:
    /// Copies the newest command into `out`. Ok: a command is there (its age is the caller's
    /// to judge from timestampUs). Invalid: flagged invalid by the source (out filled).
    /// NotReady (none yet) / Error: `out` untouched. Never blocks.
    [[nodiscard]] virtual Status read(VelocityCommand& out) = 0;

protected:
    CommandSource() = default;
    ~CommandSource() = default;
};

}  // namespace hal
