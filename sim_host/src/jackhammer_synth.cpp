// SPDX-License-Identifier: MIT
#include "sim/jackhammer_synth.hpp"

#include <algorithm>
#include <cmath>

#include "sim/rng.hpp"

namespace sim {
namespace {

double gaussian(Rng& rng) {
    // Box-Muller; 1 - u keeps the log argument in (0, 1].
    const double u1 = 1.0 - rng.uniform01();
    const double u2 = rng.uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

std::vector<double> jackhammerBlows(int sampleRateHz, double startS, double endS, double blowRateHz,
                                    std::uint64_t seed) {
    const int rate = sampleRateHz;
    Rng rng(seed);
    const std::size_t i0 = static_cast<std::size_t>(startS * rate);
    const std::size_t i1 = static_cast<std::size_t>(endS * rate);
    std::vector<double> hammer(i1 > i0 ? i1 - i0 : 0, 0.0);
    const std::size_t len = static_cast<std::size_t>(0.04 * rate);
    double blowS = startS;
    while (blowS < endS) {
        const std::size_t b = static_cast<std::size_t>(blowS * rate) - i0;
        const double gain = 0.8 + 0.4 * rng.uniform01();
        // Exhaust hiss: broadband noise for the whole cycle, louder just after the blow, so the
        // envelope is modulated at the blow rate but never falls back to the background.
        const std::size_t cycle = static_cast<std::size_t>(rate / blowRateHz);
        for (std::size_t k = 0; k < cycle && b + k < hammer.size(); ++k) {
            const double t = static_cast<double>(k) / rate;
            hammer[b + k] += 0.25 * gaussian(rng) * (0.5 + std::exp(-t / 0.015));
        }
        for (std::size_t k = 0; k < len && b + k < hammer.size(); ++k) {
            const double t = static_cast<double>(k) / rate;
            const double click = t < 0.002 ? gaussian(rng) * std::exp(-t / 0.0007) : 0.0;
            const double ring = 0.6 * std::sin(2.0 * M_PI * 2400.0 * t) * std::exp(-t / 0.008);
            const double thump = 0.5 * std::sin(2.0 * M_PI * 120.0 * t) * std::exp(-t / 0.010);
            hammer[b + k] += gain * (click + ring + thump);
        }
        blowS += (1.0 + 0.1 * (rng.uniform01() - 0.5)) / blowRateHz;
    }
    return hammer;
}

std::vector<std::int16_t> renderJackhammer(const SynthSpec& spec) {
    // Every part has its own random stream and a normalisation that does not depend on the
    // duration, so a longer rendering starts with exactly the samples of a shorter one.
    const int rate = spec.sampleRateHz;
    const std::size_t n = static_cast<std::size_t>(std::max(0.0, spec.durationS) * rate);

    // Background: white noise plus a one-pole low-pass of it (site rumble + hiss).
    // Stationary variance: 0.25 + 4 * 0.01 / (1 - 0.81) + 2 * 0.5 * 2 * 0.1 = 0.66053.
    Rng bgRng(spec.seed * 2 + 1);
    std::vector<double> mix(n);
    const double bgScale = std::pow(10.0, spec.backgroundDbfs / 20.0) / std::sqrt(0.25 + 0.04 / 0.19 + 0.2);
    double lp = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double g = gaussian(bgRng);
        lp = 0.9 * lp + 0.1 * g;
        mix[i] = bgScale * (0.5 * g + 2.0 * lp);
    }

    const double target = std::pow(10.0, spec.backgroundDbfs / 20.0) * std::pow(10.0, spec.snrDb / 20.0);
    for (std::size_t interval = 0; interval < spec.onIntervalsS.size(); ++interval) {
        const auto [startS, endS] = spec.onIntervalsS[interval];
        const std::size_t i0 = static_cast<std::size_t>(startS * rate);
        const std::vector<double> hammer =
            jackhammerBlows(rate, startS, endS, spec.blowRateHz, spec.seed * 1000003 + 17 * (interval + 1));
        double sumSq = 0.0;
        for (const double x : hammer) {
            sumSq += x * x;
        }
        const double rms = hammer.empty() ? 0.0 : std::sqrt(sumSq / static_cast<double>(hammer.size()));
        const double scale = rms > 0.0 ? target / rms : 0.0;
        for (std::size_t k = 0; k < hammer.size() && i0 + k < n; ++k) {
            mix[i0 + k] += scale * hammer[k];
        }
    }

    std::vector<std::int16_t> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const long q = std::lround(mix[i] * 32767.0);
        out[i] = static_cast<std::int16_t>(std::clamp(q, -32768L, 32767L));
    }
    return out;
}

}  // namespace sim
