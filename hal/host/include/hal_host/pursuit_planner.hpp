// SPDX-License-Identifier: MIT
#pragma once
// A scripted planner for the SIL: it publishes a velocity command straight at each waypoint in
// turn, blind to every obstacle, at a fixed rate, and goes silent in outage intervals (a crashed
// planner). It is the external command source the loop filters (app::NominalSource::External).
#include <cstdint>
#include <utility>
#include <vector>

#include "hal/command_source.hpp"
#include "hal_host/clocks.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace hal::host {

struct PursuitPlannerParams {
    std::vector<std::pair<double, double>> waypoints;  ///< [x, y] in order
    double reachToleranceM = 0.25;                     ///< a waypoint within this is reached
    double speedMps = 0.5;
    double headingGain = 1.0;  ///< omega = gain * wrap(bearing - theta), clamped to omegaMax
    double omegaMaxRadps = 1.0;
    std::uint32_t periodUs = 100000;                  ///< publishing period
    std::vector<std::pair<double, double>> outagesS;  ///< no publishing in [start, end) [s]
};

class PursuitPlanner final : public CommandSource {
public:
    /// Reads the robot's true state from `state` (the plant's), time from `clock`.
    PursuitPlanner(PursuitPlannerParams params, const PlantState& state, const Clock& clock);

    /// The newest command, published when its period came round outside an outage; the same
    /// command (with its old timestamp) between publications and through an outage, as a
    /// middleware keeps the last sample. NotReady before the first one.
    [[nodiscard]] Status read(VelocityCommand& out) override;

    /// Every waypoint reached (the planner then commands v = 0).
    [[nodiscard]] bool done() const { return index_ >= params_.waypoints.size(); }
    [[nodiscard]] std::size_t waypointIndex() const { return index_; }
    [[nodiscard]] std::uint32_t published() const { return published_; }

private:
    [[nodiscard]] bool inOutage(double tS) const;

    PursuitPlannerParams params_;
    const PlantState& state_;
    const Clock& clock_;
    VelocityCommand last_{};
    bool haveCommand_ = false;
    std::uint64_t nextPublishUs_ = 0;
    std::size_t index_ = 0;
    std::uint32_t published_ = 0;
};

}  // namespace hal::host
