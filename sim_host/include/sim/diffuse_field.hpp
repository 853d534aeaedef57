// SPDX-License-Identifier: MIT
#pragma once
// Diffuse sound at a microphone array: independent spectra per microphone, mixed per frequency
// bin by the Cholesky factor of a spherically isotropic field's coherence, sinc(w d_ab / c)
// (the method of Habets and Gannot), so every pair of microphones is as coherent as in a real
// diffuse field: nearly fully at low frequencies, hardly at all above c / (2 d). Rendered in
// the frequency domain in the robot frame; the robot's motion does not enter, as an isotropic
// field looks the same from any pose.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/site_scene.hpp"

namespace sim {

using Channels = std::vector<std::vector<double>>;  ///< [microphone][sample]

/// The reverberant tails of several sources in one site (the same impulse responses for all):
/// per microphone an exponentially decaying white noise (60 dB in rt60S, from tailStartS after
/// the direct sound), diffuse across the array, normalised so that each microphone's tail
/// carries 1 / criticalDistanceM^2 of the source's power at 1 m. directDelaysS[s]: when
/// source s's direct sound reaches the array. Sample n of result[s][m] is at t = n / rateHz.
/// All zeros without a tail (criticalDistanceM or rt60S not above 0).
[[nodiscard]] std::vector<Channels> renderTails(const std::vector<const PointSource*>& sources,
                                                const std::vector<double>& directDelaysS, const std::vector<Vec2>& mics,
                                                const SiteAcoustics& acoustics, int rateHz, std::size_t samples,
                                                std::uint64_t seed);

/// Diffuse noise with power spectrum 1 / max(f, cornerHz), unscaled (the caller sets the
/// level); Gaussian in time. Generated per bin, so periodic over the next power of two of
/// `samples`.
[[nodiscard]] Channels renderDiffuseNoise(double cornerHz, const std::vector<Vec2>& mics, double speedOfSoundMps,
                                          int rateHz, std::size_t samples, std::uint64_t seed);

}  // namespace sim
