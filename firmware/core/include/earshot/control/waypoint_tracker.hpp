// SPDX-License-Identifier: MIT
#pragma once
// Fixed-capacity waypoint sequencing: which waypoint the robot is heading for.
#include "earshot/container/vector.hpp"
#include "earshot/math/types.hpp"

namespace earshot::control {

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

    /// Gives the current waypoint up (no route to it): the next one is tracked.
    void skip() {
        if (index_ < waypoints_.size()) ++index_;
    }

    /// The waypoint being tracked (the last one once all are reached; zero if none are loaded).
    [[nodiscard]] const Vec2f& current() const {
        const int count = waypoints_.size();
        const int i = count == 0 ? 0 : (index_ < count ? index_ : count - 1);
        return waypoints_[i];
    }
    [[nodiscard]] int index() const { return index_; }
    /// Waypoint i, i in [0, count()).
    [[nodiscard]] const Vec2f& waypoint(int i) const { return waypoints_[i]; }
    [[nodiscard]] int count() const { return waypoints_.size(); }
    [[nodiscard]] bool done() const { return index_ >= waypoints_.size(); }
    [[nodiscard]] float reachTolerance() const { return reachToleranceM_; }

private:
    Vector<Vec2f, kMaxWaypoints> waypoints_;
    int index_ = 0;
    float reachToleranceM_ = 0.25f;
};

}  // namespace earshot::control
