// SPDX-License-Identifier: MIT
#pragma once
// The state the filter is given when odometry is late and noisy: each usable sample is
// predicted from its measurement time to the tick's start under the commands the loop sent
// since (latency compensation), then blended with the previous estimate predicted the same way
// (a fixed-gain observer that averages the noise). Off: the filter sees the sample as it is.
// Bounded: at most kCommandHistory commands, kSubsteps integration steps per command.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "earshot/safety/robust_margin.hpp"
#include "hal/actuator_sink.hpp"
#include "hal/odometry_source.hpp"

namespace earshot::app {

struct EstimatorConfig {
    bool enabled = false;
    /// The prediction's drive model: Acceleration applies the command's a and omega; Velocity
    /// moves speed and yaw rate toward the commands sent (the speed command, omega) with time
    /// constant lagS.
    safety::DriveResponse drive = safety::DriveResponse::Acceleration;
    float lagS = 0.0f;
    /// Velocity drives: the speed set-point integrates the filter's a (v_set += a dt) instead of
    /// restarting from the measured speed each tick, and the command leads it so that a drive
    /// of lag lagS that starts the tick at the old set-point ends it at the new one: the drive
    /// follows the filter's plan instead of trailing it. Each tick the set-point restarts within
    /// setpointWindowMps of the estimate (a stalled or slipping robot does not wind it up);
    /// safety::setpointWindow gives the window the robust margin assumes. Neither the set-point
    /// nor the command crosses zero where v + a dt does not.
    float setpointWindowMps = 0.0f;
    /// Weight of a new (predicted) measurement against the predicted estimate, in (0, 1]; 1
    /// uses the measurement alone.
    float positionGain = 1.0f;
    float headingGain = 1.0f;
    float speedGain = 1.0f;
};

class StateEstimator {
public:
    static constexpr int kCommandHistory = 8;
    static constexpr int kSubsteps = 4;

    explicit StateEstimator(const EstimatorConfig& config) : config_(config) {}

    /// The estimate at nowUs from a usable sample (sample.timestampUs <= nowUs).
    [[nodiscard]] UnicycleState update(const hal::OdomSample& sample, std::uint64_t nowUs);
    /// The command sent at timeUs (held until the next one).
    void noteCommand(const hal::ActuatorCommand& command, std::uint64_t timeUs);
    /// Forget the estimate (after unusable odometry): the next sample is taken as it is.
    void reset() { haveEstimate_ = false; }

    /// The speed command for acceleration accelMps2 over dtS from estimated speed vMps: v + a dt,
    /// or for Velocity drives the integrated set-point (restarted within setpointWindowMps of v,
    /// and on the same side of zero as v + a dt) with its lead, v_old + (v_set - v_old) /
    /// (1 - e^(-dt/lag)), which a first-order lag that starts at v_old reaches exactly at the
    /// tick's end (held on the side of zero v + a dt is on). On Velocity drives a non-finite
    /// acceleration brakes as safety::brakingCommand does.
    [[nodiscard]] float speedCommand(float vMps, float accelMps2, float dtS, float aMax);
    /// A braking tick (lost odometry, goal, no route, invalid input) sends its own command; the
    /// set-point restarts from it, so a lost sensor never leaves the robot driving or reversing.
    void restartSetpoint(float commandMps);
    [[nodiscard]] bool integratesSpeed() const {
        return config_.enabled && config_.drive == safety::DriveResponse::Velocity;
    }

    /// The state predicted from `from` (with yaw rate omega, at fromUs) to toUs under the
    /// recorded commands; omega is updated. Public for the tests.
    [[nodiscard]] UnicycleState predict(const UnicycleState& from, float& omega, std::uint64_t fromUs,
                                        std::uint64_t toUs) const;

private:
    struct SentCommand {
        std::uint64_t timeUs = 0;
        float accel = 0.0f;
        float velocity = 0.0f;
        float omega = 0.0f;
    };

    void integrate(UnicycleState& s, float& omega, const SentCommand& c, float durationS) const;

    EstimatorConfig config_;
    SentCommand history_[kCommandHistory]{};
    int count_ = 0;  ///< commands recorded (saturates at kCommandHistory)
    int next_ = 0;   ///< ring slot of the next command
    UnicycleState estimate_{};
    float estimateOmega_ = 0.0f;
    std::uint64_t estimateUs_ = 0;
    bool haveEstimate_ = false;
    float setpoint_ = 0.0f;
    bool haveSetpoint_ = false;
};

}  // namespace earshot::app
