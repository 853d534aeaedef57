// SPDX-License-Identifier: MIT
#pragma once
// An external velocity command the test sets, stamped when it is set, with a fault on demand.
#include "hal/command_source.hpp"

namespace fakes {

class ScriptedCommand final : public hal::CommandSource {
public:
    [[nodiscard]] hal::Status read(hal::VelocityCommand& out) override {
        ++reads;
        if (status != hal::Status::Ok && status != hal::Status::Invalid) {
            return status;
        }
        out = command;
        return status;
    }
    /// A new command (v, omega) that arrived at timeUs.
    void set(float vMps, float omegaRadps, std::uint64_t timeUs) {
        command = hal::VelocityCommand{vMps, omegaRadps, timeUs, true};
        status = hal::Status::Ok;
    }
    hal::VelocityCommand command{};
    hal::Status status = hal::Status::NotReady;
    int reads = 0;
};

}  // namespace fakes
