// SPDX-License-Identifier: MIT
#include "earshot/app/external_nominal.hpp"

#include "earshot/app/elapsed.hpp"
#include "earshot/app/port_status.hpp"
#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/safety/braking.hpp"

namespace earshot::app {

ExternalNominal::ExternalNominal(const ExternalCommandLimits& limits, float aMax, float omegaMax, float dtS)
    : limits_(limits), aMax_(aMax), omegaMax_(omegaMax), dtS_(dtS) {}

bool ExternalNominal::usableCommand(hal::Status status, const hal::VelocityCommand& command, std::uint64_t nowUs) {
    if (!readReturnedData(status, faults_)) {
        return false;
    }
    if (!command.valid || !math::isFinite(command.vMps) || !math::isFinite(command.omegaRadps)) {
        math::saturatingAdd(faults_.invalid);
        return false;
    }
    // A command stamped in the future counts as new (elapsedUs saturates at 0).
    if (elapsedUs(command.timestampUs, nowUs) > limits_.maxAgeUs) {
        math::saturatingAdd(faults_.stale);
        return false;
    }
    return true;
}

ExternalNominalCommand ExternalNominal::update(hal::Status status, const hal::VelocityCommand& command, float vMps,
                                               std::uint64_t nowUs) {
    ExternalNominalCommand out;
    if (!usableCommand(status, command, nowUs)) {
        braking_ = true;
        out.uNom = safety::brakingCommand(vMps, dtS_, aMax_);
        return out;
    }
    braking_ = false;
    const float vMax = limits_.vMaxMps > 0.0f ? limits_.vMaxMps : 0.0f;
    const float vMin = limits_.vReverseMaxMps > 0.0f ? -limits_.vReverseMaxMps : 0.0f;
    const float vRef = math::clampFinite(command.vMps, vMin, vMax);
    const float omega = math::clampFinite(command.omegaRadps, -omegaMax_, omegaMax_);
    if (vRef != command.vMps || omega != command.omegaRadps) {
        math::saturatingAdd(faults_.clamped);
    }
    const float tau = limits_.speedTimeConstantS > dtS_ ? limits_.speedTimeConstantS : dtS_;
    out.uNom = Vec2f(math::clampFinite((vRef - vMps) / tau, -aMax_, aMax_), omega);
    out.usable = true;
    return out;
}

}  // namespace earshot::app
