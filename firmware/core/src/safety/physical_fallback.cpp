// SPDX-License-Identifier: MIT
#include "earshot/safety/physical_fallback.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/safety/braking.hpp"

namespace earshot::safety {
namespace {

/// Closest point of the segment a-b to p.
[[nodiscard]] Vec2f closestOnSegment(const Wall& w, const Vec2f& p) {
    const Vec2f ab = w.b - w.a;
    const float len2 = ab.squaredNorm();
    float s = len2 > 0.0f ? (p - w.a).dot(ab) / len2 : 0.0f;
    s = s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
    return w.a + ab * s;
}

/// Displacement after time t under constant (a, omega) from speed v0 and heading (c0, s0): the
/// unicycle's closed-form solution, with the integrals expanded to third order in omega s when
/// |omega t| is small (where the closed form cancels in float).
[[nodiscard]] Vec2f displacement(float v0, float c0, float s0, float theta0, float a, float omega, float t) {
    if (std::fabs(omega * t) > 0.1f) {
        const math::SinCos end = math::sinCos(theta0 + omega * t);
        const float v1 = v0 + a * t;
        const float w2 = omega * omega;
        return Vec2f((v1 * end.sin - v0 * s0) / omega + a * (end.cos - c0) / w2,
                     (-v1 * end.cos + v0 * c0) / omega + a * (end.sin - s0) / w2);
    }
    const float t2 = t * t;
    const float t3 = t2 * t;
    const float t4 = t3 * t;
    const float i0 = v0 * t + a * t2 * 0.5f;
    const float i1 = v0 * t2 * 0.5f + a * t3 * (1.0f / 3.0f);
    const float i2 = v0 * t3 * (1.0f / 3.0f) + a * t4 * 0.25f;
    const float i3 = v0 * t4 * 0.25f + a * t4 * t * 0.2f;
    const float even = i0 - omega * omega * i2 * 0.5f;
    const float odd = omega * i1 - omega * omega * omega * i3 * (1.0f / 6.0f);
    return Vec2f(c0 * even - s0 * odd, s0 * even + c0 * odd);
}

/// Unit outward normal at p of every obstacle (from its centre) and wall (from its closest
/// point); false when the robot sits on a centre or a segment (no direction leads away).
template <typename F>
[[nodiscard]] bool forEachNormal(const World& world, const Vec2f& p, F&& f) {
    for (const Obstacle& o : world.obstacles) {
        const Vec2f d = p - o.center;
        const float n = d.norm();
        if (!(n > 0.0f)) return false;
        f(d / n);
    }
    for (const Wall& w : world.walls) {
        const Vec2f d = p - closestOnSegment(w, p);
        const float n = d.norm();
        if (!(n > 0.0f)) return false;
        f(d / n);
    }
    return true;
}

/// The smallest e . n over every normal n (1 when there is none).
[[nodiscard]] float worstClearance(const World& world, const Vec2f& p, const Vec2f& e) {
    float worst = 1.0f;
    const bool ok = forEachNormal(world, p, [&](const Vec2f& n) {
        const float c = e.dot(n);
        worst = c < worst ? c : worst;
    });
    return ok ? worst : -1.0f;
}

/// The heading that clears every normal by the most: the bisector of the two extreme normals.
/// All normals within 90 deg of some direction lie within 180 deg of the first one, so their
/// angles relative to it unwrap without ambiguity. False when they fit in no half-plane.
[[nodiscard]] bool retreatHeading(const World& world, const Vec2f& p, float& heading) {
    bool first = true;
    Vec2f ref = Vec2f::Zero();
    float lo = 0.0f;
    float hi = 0.0f;
    const bool ok = forEachNormal(world, p, [&](const Vec2f& n) {
        if (first) {
            ref = n;
            first = false;
            return;
        }
        const float rel = math::atan2(ref.x() * n.y() - ref.y() * n.x(), ref.dot(n));
        lo = rel < lo ? rel : lo;
        hi = rel > hi ? rel : hi;
    });
    if (!ok || first || !(hi - lo < math::kPi)) {
        return false;
    }
    heading = math::atan2(ref.y(), ref.x()) + 0.5f * (lo + hi);
    return true;
}

}  // namespace

bool closingOutsideSafeSet(const FilterOutputs& out, float c1) {
    for (const BarrierReport& b : out.barriers) {
        if (b.h2 < 0.0f && b.h2 - c1 * b.h1 < 0.0f) return true;
    }
    return false;
}

bool insideOwnBarrier(const FilterOutputs& out) {
    for (const BarrierReport& b : out.barriers) {
        if (b.h1 < kFallbackInsideH1) return true;
    }
    for (const BarrierReport& b : out.walls) {
        if (b.h1 < kFallbackInsideH1) return true;
    }
    return false;
}

bool approachesPhysical(const World& world, const UnicycleState& state, const Vec2f& u, float dtS) {
    const math::SinCos heading = math::sinCos(state.theta);
    const Vec2f p = state.position();
    const Vec2f velocity = Vec2f(heading.cos, heading.sin) * state.v;
    // Closing in at the start of the tick by more than the tolerance over a sample interval.
    const float rateLimit = -kFallbackApproachM / (dtS / static_cast<float>(kFallbackSamples));
    for (const Obstacle& o : world.obstacles) {
        const Vec2f d = p - o.center;
        if (velocity.dot(d) < rateLimit * d.norm()) return true;
    }
    for (const Wall& w : world.walls) {
        const Vec2f d = p - closestOnSegment(w, p);
        if (velocity.dot(d) < rateLimit * d.norm()) return true;
    }
    for (int k = 1; k <= kFallbackSamples; ++k) {
        const float t = dtS * static_cast<float>(k) / static_cast<float>(kFallbackSamples);
        const Vec2f q = p + displacement(state.v, heading.cos, heading.sin, state.theta, u.x(), u.y(), t);
        for (const Obstacle& o : world.obstacles) {
            const float now = (p - o.center).norm() - kFallbackApproachM;
            if (now > 0.0f && (q - o.center).squaredNorm() < now * now) return true;
        }
        for (const Wall& w : world.walls) {
            const float now = (p - closestOnSegment(w, p)).norm() - kFallbackApproachM;
            if (now > 0.0f && (q - closestOnSegment(w, q)).squaredNorm() < now * now) return true;
        }
    }
    return false;
}

Vec2f physicalFallbackCommand(const World& world, const UnicycleState& state, const FilterParams& params, float dtS) {
    const control::NominalGains& gains = params.nominal;
    const math::SinCos heading = math::sinCos(state.theta);
    const Vec2f p = state.position();
    const Vec2f e(heading.cos, heading.sin);
    // 1. A straight ray whose start moves away from a convex set keeps moving away from it (the
    //    distance to a convex set is convex along a line), so no distance ever shrinks on it.
    if (state.v >= -kFallbackRestMps && worstClearance(world, p, e) >= 0.0f) {
        const float a = (params.recoverySpeedMps - state.v) / dtS;
        return Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax), 0.0f);
    }
    // 2. Moving otherwise: brake on a straight line (the only approach this rule allows).
    if (std::fabs(state.v) > kFallbackRestMps) {
        return brakingCommand(state.v, dtS, gains.aMax);
    }
    // 3. At rest: turn in place (no displacement) toward the retreat ray, if there is one.
    Vec2f brake = brakingCommand(state.v, dtS, gains.aMax);
    float target = 0.0f;
    if (!retreatHeading(world, p, target)) {
        return brake;
    }
    const math::SinCos t = math::sinCos(target);
    if (worstClearance(world, p, Vec2f(t.cos, t.sin)) < kFallbackRetreatMargin) {
        return brake;
    }
    const float turn = math::wrapAngle(target - state.theta) / dtS;
    return Vec2f(brake.x(), math::clampFinite(turn, -gains.omegaMax, gains.omegaMax));
}

}  // namespace earshot::safety
