// SPDX-License-Identifier: MIT
// Biquad filter design.
#include "earshot/audio/biquad.hpp"

#include <cmath>

#include "earshot/math/scalar.hpp"

namespace earshot::audio {

Biquad Biquad::highPass(float cutoffHz, float sampleRateHz) {
    Biquad q;
    const float nyquist = 0.5f * sampleRateHz;
    if (!(cutoffHz > 0.0f) || !(cutoffHz < 0.9f * nyquist)) {
        return q;  // pass-through
    }
    const float w0 = math::kTwoPi * cutoffHz / sampleRateHz;
    const float cw = std::cos(w0);
    const float alpha = std::sin(w0) / (2.0f * 0.70710678f);
    const float a0 = 1.0f + alpha;
    q.b0 = (1.0f + cw) / (2.0f * a0);
    q.b1 = -(1.0f + cw) / a0;
    q.b2 = q.b0;
    q.a1 = -2.0f * cw / a0;
    q.a2 = (1.0f - alpha) / a0;
    return q;
}

}  // namespace earshot::audio
