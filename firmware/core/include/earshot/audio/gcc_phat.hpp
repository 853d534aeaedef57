// SPDX-License-Identifier: MIT
#pragma once
// GCC-PHAT of one microphone pair: the exponentially averaged, phase-transform weighted
// cross-spectrum and its cross-correlation near lag 0.
#include <array>
#include <cstddef>

#include "earshot/audio/bearing_capacity.hpp"
#include "earshot/audio/fft.hpp"

namespace earshot::audio {

/// Largest lag a pair may search by default, in samples (1.37 m of spacing at 16 kHz, 0.46 m
/// at 48 kHz): GccPhat's capacity.
inline constexpr int kMaxLagSamples = 64;
/// Most bins a band may hold by default (500-6000 Hz of a 1024-point FFT at 16 kHz is 353):
/// GccPhat's capacity.
inline constexpr int kMaxBandBins = 384;

/// The bins [firstBin, lastBin] of an fftSize-point spectrum that a GCC uses.
struct SpectralBand {
    int fftSize = kMaxFftSize;
    int firstBin = 32;
    int lastBin = 384;
    [[nodiscard]] int bins() const { return lastBin - firstBin + 1; }
};

/// The lag ranges every BasicGccPhat keeps (GccPhat::kHalo etc.).
struct GccPhatLags {
    /// Lags kept beyond maxLag for the interpolation kernels.
    static constexpr int kHalo = 10;
    /// Lags on each side beyond the kept ones that the sidelobe RMS is taken over.
    static constexpr int kSidelobeLags = 64;
};

/// GCC-PHAT of the pair (a, b). Per frame, the cross-spectrum X_a conj(X_b) of each band bin is
/// divided by its magnitude (PHAT: only the phase is kept, so a loud narrow band cannot drown
/// the rest) and averaged over frames with a forgetting factor: averaging spectra before the
/// inverse FFT gives one sharp peak where averaging per-frame delays would average outliers.
/// The correlation is normalised: r(tau) = (1/K) sum_k Re(G_k e^{i w_k tau}) over the K band
/// bins of the average G (divided by its total frame weight), so r = 1 at the delay of a fully
/// coherent source and about 1/sqrt(2 K n) RMS for n frames of incoherent noise.
///
/// The peak of r is at tau = d_a - d_b in samples, d the arrival delay at each microphone (a
/// positive lag: the sound reaches a later than b). Fixed capacity, no heap: MaxBandBins
/// complex bins of average and 2 (MaxLag + kHalo) + 1 lags (GccPhat: 384 bins and 64 lags,
/// 3.7 KB). The capacities change what fits, never a result: a band or lag range that fits two
/// instances gives bit-identical values in both. Instantiated in gcc_phat.cpp for GccPhat and
/// for CompactBearingEstimator's pairs (bearing_estimator.hpp); other capacities need a line there.
template <int MaxBandBins = kMaxBandBins, int MaxLag = kMaxLagSamples>
class BasicGccPhat : public GccPhatLags {
    static_assert(MaxBandBins >= 1 && MaxLag >= 1, "a GCC needs a bin and a lag");

public:
    struct Peak {
        float lagSamples = 0.0f;  ///< sub-sample lag of the largest r over |lag| <= maxLag
        float value = 0.0f;       ///< r there
    };

    /// band clamped to [1, fftSize/2 - 1] and at most MaxBandBins bins (from firstBin);
    /// maxLagSamples clamped to [1, min(MaxLag, fftSize/4 - kHalo)]. Clears the average.
    void configure(const SpectralBand& band, int maxLagSamples);
    /// Forgets every frame.
    void reset();

    /// Adds one frame, given the packed spectra of a and b (RealFft layout, band.fftSize
    /// points): G <- lambda G + (1 - lambda) PHAT(X_a conj X_b), W <- lambda W + (1 - lambda).
    /// A bin where |X_a X_b| is 0 (digital silence) adds 0. lambda in [0, 1) (the caller
    /// validates it).
    void accumulate(const float* spectrumA, const float* spectrumB, float lambda);
    /// A frame that was skipped: the average and its weight decay by lambda.
    void age(float lambda);
    /// Total frame weight W of the average: 1 - lambda^n after n frames, times lambda per skip.
    [[nodiscard]] float weight() const { return weight_; }

    /// r at lags |tau| <= maxLag + kHalo from one inverse FFT of the average, and the RMS of r
    /// over the next kSidelobeLags lags on each side (the sidelobe level near the peak, which
    /// does not depend on the zero padding). work: fftSize floats, overwritten.
    void correlate(const RealFft& fft, float* work);

    [[nodiscard]] int maxLag() const { return maxLag_; }
    /// r at an integer lag, 0 beyond maxLag + kHalo.
    [[nodiscard]] float at(int lag) const;
    /// r at a fractional lag by a 16-tap Kaiser-windowed sinc (band-limited interpolation,
    /// within 0.5 % of the exact correlation up to 0.8 Nyquist). |lag| <= maxLag + 1, else 0.
    [[nodiscard]] float interpolate(float lag) const;
    /// r at a fractional lag by a 4-tap cubic (Catmull-Rom): cheap, for a coarse search (inline:
    /// it runs once per pair and grid azimuth). |lag| <= maxLag + 1, else 0.
    [[nodiscard, gnu::always_inline]] float interpolateCubic(float lag) const {
        const float limit = static_cast<float>(maxLag_ + 1);
        if (!(lag >= -limit && lag <= limit)) {  // also NaN
            return 0.0f;
        }
        const float pos = lag + static_cast<float>(window_);  // >= kHalo - 1 > 0: truncation is floor
        const int base = static_cast<int>(pos);
        const float f = pos - static_cast<float>(base);
        const float* r = lags_.data() + (base - 1);
        const float c1 = 0.5f * (r[2] - r[0]);
        const float c2 = r[0] - 2.5f * r[1] + 2.0f * r[2] - 0.5f * r[3];
        const float c3 = 0.5f * (r[3] - r[0]) + 1.5f * (r[1] - r[2]);
        return r[1] + f * (c1 + f * (c2 + f * c3));
    }
    /// The largest r over |lag| <= maxLag, refined to a fraction of a sample by two parabolic
    /// steps on the band-limited interpolation (half and an eighth of a sample apart).
    [[nodiscard]] Peak peak() const;
    /// RMS of r over the sidelobe lags (0 before the first correlate()).
    [[nodiscard]] float sidelobeRms() const { return sidelobeRms_; }

private:
    std::array<float, std::size_t{2} * MaxBandBins> cross_{};  // averaged PHAT cross-spectrum (re, im) per band bin
    std::array<float, std::size_t{2} * (MaxLag + kHalo) + 1> lags_{};  // r(tau) for tau = -window..window
    SpectralBand band_{};
    float weight_ = 0.0f;
    float sidelobeRms_ = 0.0f;
    int maxLag_ = 1;
    int window_ = 1 + kHalo;  // maxLag_ + kHalo
};

/// The default capacities: any band of a 1024-point FFT the bearing estimator allows, 64 lags.
using GccPhat = BasicGccPhat<>;
extern template class BasicGccPhat<>;
extern template class BasicGccPhat<kCompactBandBins, kCompactLagSamples>;

}  // namespace earshot::audio
