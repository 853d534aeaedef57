// SPDX-License-Identifier: MIT
#pragma once
// A second-order IIR section.

namespace earshot::audio {

/// Direct-form-I biquad (float). Coefficients normalised so a0 = 1.
struct Biquad {
    float b0 = 1.0f, b1 = 0.0f, b2 = 0.0f, a1 = 0.0f, a2 = 0.0f;
    float x1 = 0.0f, x2 = 0.0f, y1 = 0.0f, y2 = 0.0f;

    [[nodiscard]] float step(float x) {
        const float y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
        x2 = x1;
        x1 = x;
        y2 = y1;
        y1 = y;
        return y;
    }
    void clearState() { x1 = x2 = y1 = y2 = 0.0f; }
    /// Second-order Butterworth high-pass (RBJ cookbook, Q = 1/sqrt 2).
    static Biquad highPass(float cutoffHz, float sampleRateHz);
};

}  // namespace earshot::audio
