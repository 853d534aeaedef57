// SPDX-License-Identifier: MIT
#include "earshot/control/waypoint_tracker.hpp"

#include "earshot/math/scalar.hpp"

namespace earshot::control {

int WaypointTracker::load(const Vec2f* waypoints, int count, float reachToleranceM) {
    waypoints_.clear();
    index_ = 0;
    reachToleranceM_ = reachToleranceM;
    if (waypoints == nullptr || count <= 0) {
        return 0;
    }
    const int kept = count < kMaxWaypoints ? count : kMaxWaypoints;
    for (int i = 0; i < kept; ++i) {
        (void)waypoints_.push(waypoints[i]);
    }
    return kept;
}

bool WaypointTracker::update(const Vec2f& position) {
    if (index_ < waypoints_.size() && math::isFinite(position)) {
        const Vec2f delta = waypoints_[index_] - position;
        if (delta.squaredNorm() <= reachToleranceM_ * reachToleranceM_) {
            ++index_;
        }
    }
    return done();
}

}  // namespace earshot::control
