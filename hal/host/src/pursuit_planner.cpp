// SPDX-License-Identifier: MIT
#include "hal_host/pursuit_planner.hpp"

#include <algorithm>
#include <cmath>

namespace hal::host {

PursuitPlanner::PursuitPlanner(PursuitPlannerParams params, const PlantState& state, const Clock& clock)
    : params_(std::move(params)), state_(state), clock_(clock) {}

bool PursuitPlanner::inOutage(double tS) const {
    return std::any_of(params_.outagesS.begin(), params_.outagesS.end(),
                       [tS](const auto& o) { return tS >= o.first && tS < o.second; });
}

Status PursuitPlanner::read(VelocityCommand& out) {
    const std::uint64_t now = clock_.nowUs();
    if (now >= nextPublishUs_) {
        while (nextPublishUs_ <= now) {
            nextPublishUs_ += params_.periodUs > 0 ? params_.periodUs : 1u;
        }
        if (!inOutage(static_cast<double>(now) * 1e-6)) {
            while (!done()) {
                const auto& w = params_.waypoints[index_];
                if (std::hypot(w.first - state_.x, w.second - state_.y) > params_.reachToleranceM) break;
                ++index_;
            }
            double v = 0.0;
            double omega = 0.0;
            if (!done()) {
                const auto& w = params_.waypoints[index_];
                const double bearing = std::atan2(w.second - state_.y, w.first - state_.x);
                const double error = std::remainder(bearing - state_.theta, 2.0 * M_PI);
                v = params_.speedMps;
                omega = std::clamp(params_.headingGain * error, -params_.omegaMaxRadps, params_.omegaMaxRadps);
            }
            last_ = VelocityCommand{static_cast<float>(v), static_cast<float>(omega), now, true};
            haveCommand_ = true;
            ++published_;
        }
    }
    if (!haveCommand_) {
        return Status::NotReady;
    }
    out = last_;
    return Status::Ok;
}

}  // namespace hal::host
