// SPDX-License-Identifier: MIT
#pragma once
// A diesel generator, the site's usual second directional source: loud, steady, harmonic.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sim {

/// `samples` samples at rateHz, unit RMS: a harmonic series on the firing frequency firingHz
/// (harmonics up to 2 kHz with amplitudes 1 / h and random phases, the engine speed wandering
/// +-0.5 % at 0.3 Hz) plus broadband mechanical noise 10 dB below it (white, one-pole low-pass
/// at about 1 kHz). Deterministic per seed.
[[nodiscard]] std::vector<double> generatorSound(int rateHz, std::size_t samples, double firingHz, std::uint64_t seed);

}  // namespace sim
