// SPDX-License-Identifier: MIT
#include "earshot/app/risk_sample.hpp"

#include "earshot/math/saturate.hpp"

namespace earshot::app {

float enforceableRisk(const RiskSample& sample, RiskFaults& faults) {
    float z = sample.z;
    if (sample.faulted) {
        math::saturatingAdd(faults.audioFault);
        z = 1.0f;
    }
    if (!(z >= 0.0f && z <= 1.0f)) {
        math::saturatingAdd(faults.riskInvalid);
        z = 1.0f;
    }
    return z;
}

}  // namespace earshot::app
