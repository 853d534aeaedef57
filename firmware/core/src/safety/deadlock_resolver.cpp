// SPDX-License-Identifier: MIT
#include "earshot/safety/deadlock_resolver.hpp"

#include <cmath>

#include "earshot/cbf/backstepping.hpp"
#include "earshot/cbf/quadratic_barrier.hpp"
#include "earshot/cbf/segment_barrier.hpp"
#include "earshot/math/saturate.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::safety {
namespace {

/// The barrier a report describes, around `center` (a circle when the semi-axes are equal).
cbf::QuadraticBarrier reportedBarrier(const Vec2f& center, const BarrierReport& b) {
    return b.semiMajorM == b.semiMinorM ? cbf::makeCircle(center, b.semiMinorM)
                                        : cbf::makeEllipse(center, b.semiMajorM, b.semiMinorM, b.phiRad);
}

/// Smallest h1 over all circles/ellipses and walls of `in` at point p (static sizes, full risk)
/// where it is negative; where it is not, a value >= 0 (a barrier whose larger semi-axis does not
/// reach p has h1 > 0 there and is not evaluated), which is all the escape's choice needs.
float clearanceAt(const World& world, const FilterOutputs& previous, const Vec2f& p, int skip) {
    float worst = 1e30f;
    for (int i = 0; i < world.obstacles.size() && i < previous.barriers.size(); ++i) {
        if (i == skip) continue;
        const Obstacle& o = world.obstacles[i];
        const BarrierReport& b = previous.barriers[i];
        const float reach = b.semiMajorM > b.semiMinorM ? b.semiMajorM : b.semiMinorM;
        if ((p - o.center).squaredNorm() > 1.02f * reach * reach) continue;  // 1 % slack for rounding
        const float h = cbf::geometryOf(reportedBarrier(o.center, b), p).h1;
        worst = h < worst ? h : worst;
    }
    for (const Wall& w : world.walls) {
        const float h = cbf::geometryOf(cbf::SegmentBarrier{w.a, w.b, w.clearanceM}, p).h1;
        worst = h < worst ? h : worst;
    }
    return worst;
}

/// Smallest h1 of a quadratic barrier along the segment p -> q (closed form: the quadratic in the
/// segment parameter is minimised at t* clamped to [0, 1]).
float minH1AlongSegment(const cbf::QuadraticBarrier& barrier, const Vec2f& p, const Vec2f& q) {
    const Vec2f d = p - barrier.center;
    const Vec2f s = q - p;
    const float sQs = s.dot(barrier.q * s);
    const float sQd = s.dot(barrier.q * d);
    float t = sQs > 0.0f ? -sQd / sQs : 0.0f;
    t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
    const Vec2f x = d + s * t;
    return x.dot(barrier.q * x) - 1.0f;
}

}  // namespace

void DeadlockResolver::reset() {
    stalledS_ = 0.0f;
    escapeS_ = 0.0f;
    escaping_ = false;
    blocker_ = -1;
    preferredSide_ = 0.0f;
}

Vec2f DeadlockResolver::update(const World& world, const FilterInputs& in, const FilterOutputs& previous,
                               float waypointReachM) {
    const Vec2f p = in.state.position();
    const Vec2f& waypoint = in.goal;
    if (!math::isFinite(p) || !math::isFinite(waypoint)) {
        return waypoint;  // the filter brakes on bad input anyway
    }
    if (escaping_) {
        escapeS_ += dtS_;
        const bool reached = (subGoal_ - p).squaredNorm() <= params_.reachM * params_.reachM;
        // Past the obstacle's middle (towards the waypoint), or the straight line to the
        // waypoint clears the blocking barrier with room to spare: the way is open again.
        const bool passed = (p - blockerCenter_).dot(escapeDirection_) > 0.0f;
        bool inView = false;
        if (blocker_ >= 0 && blocker_ < previous.barriers.size()) {
            const BarrierReport& b = previous.barriers[blocker_];
            inView = minH1AlongSegment(reportedBarrier(blockerCenter_, b), p, waypoint) > params_.clearViewH1;
        }
        if (reached || passed || inView) {
            escaping_ = false;
            stalledS_ = 0.0f;
            preferredSide_ = 0.0f;
        } else if (escapeS_ > params_.timeoutS) {
            escaping_ = false;
            stalledS_ = 0.0f;
            preferredSide_ = -preferredSide_;  // that side did not work: next time the other
        } else {
            return subGoal_;
        }
    }

    // Stall detection: slow, not at the waypoint, an obstacle barrier close and ahead.
    const Vec2f toWaypoint = waypoint - p;
    int blocker = -1;
    float blockerH1 = params_.blockingH1;
    for (int i = 0; i < world.obstacles.size() && i < previous.barriers.size(); ++i) {
        const BarrierReport& b = previous.barriers[i];
        // Blocking: close, and heading for the waypoint would lower h1 (the barrier's outward
        // normal opposes the way to go), whichever side of the obstacle the robot is on.
        if (b.h1 < blockerH1 && b.gradH1.dot(toWaypoint) < 0.0f) {
            blocker = i;
            blockerH1 = b.h1;
        }
    }
    const bool slow = std::fabs(in.state.v) < params_.stallSpeedMps;
    const bool away = toWaypoint.squaredNorm() > waypointReachM * waypointReachM;
    stalledS_ = (slow && away && blocker >= 0) ? stalledS_ + dtS_ : 0.0f;
    if (stalledS_ < params_.stallTimeS) {
        return waypoint;
    }

    // Escape: a sideways step. The sub-goal keeps the robot's own coordinate along the
    // obstacle->waypoint axis and moves across it to the barrier's half-width plus the
    // clearance. The straight path there stays at least as far from the centre as the robot is
    // now (so the barrier does not block it), and from there the waypoint is in clear view.
    // Prefer the robot's own side, unless the other is clearly freer or a timeout said so.
    const Obstacle& o = world.obstacles[blocker];
    const BarrierReport& b = previous.barriers[blocker];
    Vec2f axis = waypoint - o.center;
    const float axisNorm = axis.norm();
    axis = axisNorm > 1e-6f ? Vec2f(axis / axisNorm) : Vec2f(1.0f, 0.0f);
    const Vec2f across(-axis.y(), axis.x());
    const float offset = b.semiMinorM + params_.clearanceM;
    const Vec2f base = o.center + axis * (p - o.center).dot(axis);
    const Vec2f left = base + across * offset;
    const Vec2f right = base - across * offset;
    const float leftClear = clearanceAt(world, previous, left, blocker);
    const float rightClear = clearanceAt(world, previous, right, blocker);
    float side = (p - o.center).dot(across) >= 0.0f ? 1.0f : -1.0f;
    if (preferredSide_ != 0.0f) {
        side = preferredSide_;
    } else {
        const float own = side > 0.0f ? leftClear : rightClear;
        const float other = side > 0.0f ? rightClear : leftClear;
        if (own < 0.0f && other > own) side = -side;
    }
    preferredSide_ = side;
    subGoal_ = side > 0.0f ? left : right;
    escapeDirection_ = axis;
    blockerCenter_ = o.center;
    blocker_ = blocker;
    escaping_ = true;
    escapeS_ = 0.0f;
    math::saturatingAdd(escapes_);
    return subGoal_;
}

}  // namespace earshot::safety
