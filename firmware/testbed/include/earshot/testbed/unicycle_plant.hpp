// SPDX-License-Identifier: MIT
#pragma once
// On-target plant model for processor-in-the-loop runs: the augmented unicycle integrated with
// explicit Euler under a zero-order hold, using the core's own sin/cos so the host computes the
// same bits. It is both the odometry the loop reads and the drive the loop commands.
// Plain portable C++: the PIL host build compiles this same file.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "hal/actuator_sink.hpp"
#include "hal/odometry_source.hpp"

namespace earshot::testbed {

class UnicyclePlant final : public hal::OdometrySource, public hal::ActuatorSink {
public:
    UnicyclePlant(const UnicycleState& initial, float dtS) : state_(initial), dtS_(dtS) {}
    ~UnicyclePlant() = default;

    hal::Status read(hal::OdomSample& out) override;
    hal::Status write(const hal::ActuatorCommand& command) override;

    /// Integrates one period dtS with the last command written: x += v cos(theta) dt,
    /// y += v sin(theta) dt, theta = wrap(theta + omega dt), v += a dt. Stamps the sample nowUs.
    void advance(std::uint64_t nowUs);

    [[nodiscard]] const UnicycleState& state() const { return state_; }
    [[nodiscard]] std::uint32_t commandsReceived() const { return commands_; }

private:
    UnicycleState state_;
    float dtS_;
    hal::ActuatorCommand command_{};
    std::uint64_t stampUs_ = 0;
    std::uint32_t commands_ = 0;
};

}  // namespace earshot::testbed
