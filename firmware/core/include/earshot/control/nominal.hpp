// SPDX-License-Identifier: MIT
#pragma once
// The paper's nominal waypoint-following command and fixed-capacity waypoint sequencing.
#include <array>
#include <cstdint>

#include "earshot/math/types.hpp"

namespace earshot::control {

struct NominalGains {
    float k1 = 1.0f;       ///< speed gain [1/s]
    float k2 = 1.0f;       ///< heading gain [1/s]
    float vDesMps = 0.5f;  ///< desired forward speed [m/s]
    float aMax = 2.5f;     ///< |a| bound [m/s^2]
    float omegaMax = 1.0f; ///< |omega| bound [rad/s]
};

/// a_nom = -k1 (v - v_des), omega_nom = -k2 wrap(theta - theta_des), theta_des = heading to the
/// target, both saturated to the box. A non-finite state or target gives (0, 0).
[[nodiscard]] Vec2f nominalCommand(const UnicycleState& state, const Vec2f& target,
                                   const NominalGains& gains);

inline constexpr int kMaxWaypoints = 32;

/// Advances through up to kMaxWaypoints waypoints: the current one is reached when the robot is
/// within the reach tolerance of it. Plain data; no allocation.
class WaypointTracker {
public:
    WaypointTracker() = default;

    /// Loads waypoints (extra ones beyond kMaxWaypoints are ignored; returns how many were kept).
    int load(const Vec2f* waypoints, int count, float reachToleranceM);

    /// Advances past every waypoint within tolerance of position (at most one per call, so the
    /// robot never skips a waypoint it did not pass). Returns true when all are reached.
    bool update(const Vec2f& position);

    /// The waypoint being tracked (the last one once all are reached; zero if none are loaded).
    [[nodiscard]] const Vec2f& current() const {
        const int i = count_ == 0 ? 0 : (index_ < count_ ? index_ : count_ - 1);
        return waypoints_[static_cast<unsigned>(i)];
    }
    [[nodiscard]] int index() const { return index_; }
    [[nodiscard]] int count() const { return count_; }
    [[nodiscard]] bool done() const { return index_ >= count_; }
    [[nodiscard]] float reachTolerance() const { return reachToleranceM_; }

private:
    std::array<Vec2f, kMaxWaypoints> waypoints_{};
    int count_ = 0;
    int index_ = 0;
    float reachToleranceM_ = 0.25f;
};

}  // namespace earshot::control
