// SPDX-License-Identifier: MIT
#include "earshot/control/nominal.hpp"

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::control {

Vec2f nominalCommand(const UnicycleState& state, const Vec2f& target, const NominalGains& gains) {
    if (!math::isFinite(state) || !math::isFinite(target)) {
        return Vec2f::Zero();
    }
    const float thetaDes = math::atan2(target.y() - state.y, target.x() - state.x);
    const float a = -gains.k1 * (state.v - gains.vDesMps);
    const float omega = -gains.k2 * math::wrapAngle(state.theta - thetaDes);
    return Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax),
                 math::clampFinite(omega, -gains.omegaMax, gains.omegaMax));
}

int WaypointTracker::load(const Vec2f* waypoints, int count, float reachToleranceM) {
    count_ = 0;
    index_ = 0;
    reachToleranceM_ = reachToleranceM;
    if (waypoints == nullptr || count <= 0) {
        return 0;
    }
    const int kept = count < kMaxWaypoints ? count : kMaxWaypoints;
    for (int i = 0; i < kept; ++i) {
        waypoints_[static_cast<unsigned>(i)] = waypoints[i];
    }
    count_ = kept;
    return kept;
}

bool WaypointTracker::update(const Vec2f& position) {
    if (index_ < count_ && math::isFinite(position)) {
        const Vec2f delta = waypoints_[static_cast<unsigned>(index_)] - position;
        if (delta.squaredNorm() <= reachToleranceM_ * reachToleranceM_) {
            ++index_;
        }
    }
    return done();
}

}  // namespace earshot::control
