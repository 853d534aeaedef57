// SPDX-License-Identifier: MIT
#pragma once
// Reads a sampled signal between its samples: band-limited interpolation by a Kaiser-windowed
// sinc, for exact fractional (and time-varying) propagation delays in the site renderer.
#include <array>
#include <cstddef>
#include <vector>

namespace sim {

/// The value at a fractional sample position of a signal sampled at integer positions:
/// sum_k x[k] h(position - k), h = sinc times a Kaiser window (beta 8, 48 taps). As a delay it
/// is within 1.1e-4 of the ideal e^{-i w d} up to 0.42 of the sample rate (6.7 kHz at 16 kHz;
/// the bearing estimator's band ends at 0.4 at most), 1.4e-3 at 0.45; content closer to
/// Nyquist is attenuated. The kernel is tabulated at 1/512 sample and read with linear
/// interpolation (error below 1e-6).
class FractionalDelay {
public:
    static constexpr int kHalfTaps = 24;  ///< taps on each side of the position
    static constexpr int kPhases = 512;   ///< table entries per sample

    /// The kernel at one fractional position: x[first + t] is weighed by weight[t].
    struct Taps {
        long first = 0;
        double fraction = -1.0;  ///< position - floor(position) the weights are for
        std::array<double, 2 * kHalfTaps> weight{};
    };

    /// The shared kernel (built once).
    [[nodiscard]] static const FractionalDelay& instance();

    FractionalDelay();
    /// x at `position` (samples); samples outside [0, size) count as 0.
    [[nodiscard]] double at(const double* x, std::size_t size, double position) const;
    /// The taps for `position`; the weights are recomputed only when the fraction changed
    /// (a constant delay moves first by one sample per sample and keeps its weights).
    void place(double position, Taps& taps) const;
    /// x under the taps; samples outside [0, size) count as 0.
    [[nodiscard]] static double apply(const double* x, std::size_t size, const Taps& taps);
    /// The kernel h(offset) itself, from the table (0 for |offset| >= kHalfTaps).
    [[nodiscard]] double kernel(double offset) const;

private:
    std::vector<double> table_;  // h at offsets -kHalfTaps + j / kPhases
};

}  // namespace sim
