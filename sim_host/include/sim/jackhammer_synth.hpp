// SPDX-License-Identifier: MIT
#pragma once
// Renders an on/off jackhammer timeline as a synthetic 16-bit signal: a quiet broadband site
// background, and during each ON interval a train of blows (a 2 ms broadband click, 2.4 kHz
// ringing decaying over ~8 ms, a 120 Hz thump, exhaust hiss over the whole cycle) at blowRateHz with +-5 % jitter. The jackhammer is
// scaled so that its RMS over the ON time is snrDb (power dB) above the background RMS.
#include <cstdint>
#include <utility>
#include <vector>

namespace sim {

struct SynthSpec {
    int sampleRateHz = 16000;
    double durationS = 60.0;
    std::vector<std::pair<double, double>> onIntervalsS;
    double snrDb = 20.0;
    double blowRateHz = 20.0;
    double backgroundDbfs = -40.0;  ///< background RMS re full scale
    std::uint64_t seed = 1;
};

[[nodiscard]] std::vector<std::int16_t> renderJackhammer(const SynthSpec& spec);

/// The jackhammer alone, unscaled, for one ON interval [startS, endS): the blows renderJackhammer
/// mixes in (sample 0 is at startS), from the random stream `seed`. The multichannel site
/// renderer takes its source from here.
[[nodiscard]] std::vector<double> jackhammerBlows(int sampleRateHz, double startS, double endS, double blowRateHz,
                                                  std::uint64_t seed);

}  // namespace sim
