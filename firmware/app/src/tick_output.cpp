// SPDX-License-Identifier: MIT
#include "earshot/app/tick_output.hpp"

namespace earshot::app {

hal::ActuatorCommand actuatorCommand(const safety::FilterOutputs& outputs, std::uint64_t timeUs) {
    hal::ActuatorCommand command;
    command.accelMps2 = outputs.u.x();
    command.omegaRadps = outputs.u.y();
    command.velocityMps = outputs.vCommandMps;
    command.timestampUs = timeUs;
    return command;
}

void describeOutputs(const safety::FilterOutputs& outputs, hal::TelemetryRecord& record) {
    record.u = outputs.u;
    record.uNom = outputs.uNom;
    record.filterStatus = static_cast<std::uint8_t>(outputs.status);
    record.barrierCount = outputs.barriers.size();
    for (int i = 0; i < outputs.barriers.size(); ++i) {
        const safety::BarrierReport& b = outputs.barriers[i];
        record.barriers[static_cast<unsigned>(i)] = hal::BarrierTelemetry{b.h1, b.h2, b.lgH2, b.rhs};
    }
}

}  // namespace earshot::app
