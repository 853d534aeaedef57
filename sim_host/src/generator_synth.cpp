// SPDX-License-Identifier: MIT
#include "sim/generator_synth.hpp"

#include <algorithm>
#include <cmath>

#include "sim/gaussian.hpp"

namespace sim {

std::vector<double> generatorSound(int rateHz, std::size_t samples, double firingHz, std::uint64_t seed) {
    Gaussian gauss(seed);
    Rng& rng = gauss.rng();
    const double rate = static_cast<double>(rateHz);
    const int harmonics = std::max(1, static_cast<int>(2000.0 / firingHz));
    std::vector<double> amplitude(static_cast<std::size_t>(harmonics));
    std::vector<double> cosOffset(static_cast<std::size_t>(harmonics));
    std::vector<double> sinOffset(static_cast<std::size_t>(harmonics));
    for (int h = 0; h < harmonics; ++h) {
        const auto k = static_cast<std::size_t>(h);
        const double offset = 2.0 * M_PI * rng.uniform01();
        amplitude[k] = 1.0 / (h + 1);
        cosOffset[k] = std::cos(offset);
        sinOffset[k] = std::sin(offset);
    }
    const double wanderPhase = 2.0 * M_PI * rng.uniform01();
    std::vector<double> tone(samples, 0.0);
    double phase = 0.0;  // of the fundamental
    for (std::size_t i = 0; i < samples; ++i) {
        const double t = static_cast<double>(i) / rate;
        const double f = firingHz * (1.0 + 0.005 * std::sin(2.0 * M_PI * 0.3 * t + wanderPhase));
        phase = std::fmod(phase + 2.0 * M_PI * f / rate, 2.0 * M_PI);
        // Harmonic h's phase h * phase by repeated rotation (one complex product per harmonic).
        const double c = std::cos(phase);
        const double s = std::sin(phase);
        double re = 1.0;
        double im = 0.0;
        double sum = 0.0;
        for (int h = 0; h < harmonics; ++h) {
            const double nr = re * c - im * s;
            im = re * s + im * c;
            re = nr;
            const auto k = static_cast<std::size_t>(h);
            sum += amplitude[k] * (im * cosOffset[k] + re * sinOffset[k]);  // sin((h + 1) phase + offset)
        }
        tone[i] = sum;
    }
    double tonePower = 0.0;
    for (const double v : tone) {
        tonePower += v * v;
    }
    tonePower /= static_cast<double>(samples > 0 ? samples : 1);
    // Noise: a one-pole low-pass (pole 0.67: -3 dB near 1 kHz at 16 kHz) of white noise,
    // stationary variance 0.33^2 / (1 - 0.67^2) = 0.198.
    const double noiseGain = std::sqrt(0.1 * tonePower / 0.198);
    double lowPass = 0.0;
    std::vector<double> out(samples);
    double total = 0.0;
    for (std::size_t i = 0; i < samples; ++i) {
        lowPass = 0.67 * lowPass + 0.33 * gauss.next();
        out[i] = tone[i] + noiseGain * lowPass;
        total += out[i] * out[i];
    }
    const double rms = std::sqrt(total / static_cast<double>(samples > 0 ? samples : 1));
    if (rms > 0.0) {
        for (double& v : out) {
            v /= rms;
        }
    }
    return out;
}

}  // namespace sim
