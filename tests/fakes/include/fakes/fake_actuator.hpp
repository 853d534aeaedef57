// SPDX-License-Identifier: MIT
#pragma once
// Actuator fake: keeps the last command, counts the writes, returns the status the test sets.
#include "hal/actuator_sink.hpp"

namespace fakes {

class FakeActuator final : public hal::ActuatorSink {
public:
    [[nodiscard]] hal::Status write(const hal::ActuatorCommand& c) override {
        last = c;
        ++writes;
        return status;
    }
    hal::ActuatorCommand last{};
    int writes = 0;
    hal::Status status = hal::Status::Ok;
};

}  // namespace fakes
