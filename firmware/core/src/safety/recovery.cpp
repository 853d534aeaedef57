// SPDX-License-Identifier: MIT
#include "earshot/safety/recovery.hpp"

#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace earshot::safety {

bool recoveryCommand(const FilterParams& params, const FilterOutputs& reports, const UnicycleState& state, float dtS,
                     Vec2f& command) {
    const BarrierReport* worst = nullptr;
    for (const BarrierReport& b : reports.barriers) {
        if (b.h1 < 0.0f && (worst == nullptr || b.h1 < worst->h1)) worst = &b;
    }
    for (const BarrierReport& b : reports.walls) {
        if (b.h1 < 0.0f && (worst == nullptr || b.h1 < worst->h1)) worst = &b;
    }
    if (worst == nullptr) {
        // Outside a barrier but outside its backstepped safe set too (h2 < 0) and closing in
        // (dh1/dt = h2 - c1 h1 < 0), e.g. a fast start toward an obstacle: the CBF condition
        // only lets h2 recover, so brake on a straight line, the one motion whose stopping
        // path is known.
        for (const BarrierReport& b : reports.barriers) {
            if (b.h2 < 0.0f && b.h2 - params.c1 * b.h1 < 0.0f && state.v > 0.0f) {
                command = Vec2f(math::clampFinite(-state.v / dtS, -params.nominal.aMax, params.nominal.aMax), 0.0f);
                return true;
            }
        }
        return false;
    }
    if (!(worst->gradH1.squaredNorm() > 0.0f)) {
        return false;
    }
    const control::NominalGains& gains = params.nominal;
    const math::SinCos heading = math::sinCos(state.theta);
    const float outward = math::atan2(worst->gradH1.y(), worst->gradH1.x());
    const float headingError = math::wrapAngle(state.theta - outward);
    const bool facingOut = headingError < 1.0f && headingError > -1.0f;  // within ~57 deg
    // Moving deeper (dh1/dt < 0): brake; else turn, then drive out.
    const float inward = state.v * (worst->gradH1.x() * heading.cos + worst->gradH1.y() * heading.sin);
    const float vTarget = facingOut ? params.recoverySpeedMps : 0.0f;
    // Brake to a stop within one tick (not beyond: a full -a_max from a creeping speed
    // reverses the robot into whatever is behind it before the next tick can react).
    const float a = inward < 0.0f ? -state.v / dtS : -(state.v - vTarget) / dtS;
    command = Vec2f(math::clampFinite(a, -gains.aMax, gains.aMax),
                    math::clampFinite(-2.0f * gains.k2 * headingError, -gains.omegaMax, gains.omegaMax));
    return true;
}

}  // namespace earshot::safety
