// SPDX-License-Identifier: MIT
#pragma once
// Odometry port: the robot's estimated pose and forward speed.
#include <cstdint>

#include "earshot/math/types.hpp"
#include "hal/port.hpp"
#include "hal/status.hpp"

namespace hal {

/// One odometry sample. Frame: world x/y [m], heading theta [rad] from +x, speed v [m/s] forward.
struct OdomSample {
    earshot::UnicycleState state{};
    std::uint64_t timestampUs = 0;  ///< when the sample was measured (Clock time base)
    bool valid = false;             ///< the source's own health flag
};

class OdometrySource : public Port {
public:
    /// Copies the newest sample into `out`. Ok: fresh and valid. Invalid: sample flagged invalid
    /// by the source (out filled). NotReady/Error: `out` untouched. Never blocks.
    [[nodiscard]] virtual Status read(OdomSample& out) = 0;

protected:
    OdometrySource() = default;
    ~OdometrySource() = default;
};

}  // namespace hal
