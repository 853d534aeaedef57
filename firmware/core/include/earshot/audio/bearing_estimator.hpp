// SPDX-License-Identifier: MIT
#pragma once
// Direction of arrival of a broadband source (a jackhammer) from 2-4 microphones: GCC-PHAT per
// pair and a steered search over azimuth.
#include <array>
#include <cstdint>

#include "earshot/audio/bearing_capacity.hpp"
#include "earshot/audio/bearing_config.hpp"
#include "earshot/audio/bearing_estimate.hpp"
#include "earshot/audio/fft.hpp"
#include "earshot/audio/gcc_phat.hpp"

namespace earshot::audio {

/// Streaming bearing estimator. Feed interleaved frames (one sample per microphone each) of any
/// length. Every sample enters a frameSamples ring per microphone; one frame per update
/// interval is analysed:
///  0. which frame: the one with a blow onset at 3/8 of it (where the Hann window is high and
///     the blow's ringing still fits), the first onset of the interval; an onset is a 2 ms block
///     of channel 0's first-difference energy above 4 times its running mean. Without an onset
///     (a steady source) the interval's last frameSamples. Frames taken at fixed places would
///     lock onto a blow train at a multiple of the update rate and could miss every blow.
///  1. per microphone: Hann window, zero padding to fftSize, real FFT;
///  2. per pair (all of them: 1, 3 or 6): the PHAT cross-spectrum into its average (GccPhat);
///  3. per pair: inverse FFT to the normalised correlation r_p at |lag| <= d_p fs / c + 1;
///  4. steered response: P(theta) = mean over pairs of r_p(tau_p(theta)), tau_p the far-field
///     plane-wave delay of the pair for a source at azimuth theta; maximised on a grid (fine
///     enough that no pair's delay moves more than 0.75 sample between points, with cubic
///     interpolation of r), then refined with the band-limited interpolation by a short hill
///     climb and two parabolic steps.
/// Frames and calls need no alignment: any split of the same stream gives bit-identical
/// estimates, and int16 input gives the same as float input of x / 32768.
///
/// Invalid input, never undefined behaviour:
///  - a non-finite sample, or one beyond +-64 full scale, skips every frame it is in
///    (skippedFrames()); so do missing samples (noteMissing) and a call whose channel count is
///    not micCount (counted in rejectedCalls(), its frames treated as missing). A skipped frame
///    ages the average, so the confidence decays by the forgetting factor per skip; once the
///    average's weight is below 2 % the estimate is forgotten (valid false, confidence 0).
///  - a config value out of range is replaced by the nearest supported (or the default) value
///    and valid() is false; the estimator still runs.
///  - a geometry it cannot use (a non-finite position, two microphones closer than 5 mm, a pair
///    farther apart than MaxLag - 1 samples of travel) disables it: usable() and
///    valid() are false and the estimate stays invalid with confidence 0.
///
/// No heap, no recursion, bounded loops. Every buffer has a compile-time capacity: MaxMics
/// microphones (2..kMaxMics), FFTs of up to MaxFft points (a power of two, 64..kMaxFftSize),
/// bands of up to MaxBandBins bins and pairs up to MaxLag - 1 samples of travel apart. A config
/// beyond a capacity is treated like any config out of range (above). The capacities change
/// what fits, never a result: a config that fits two instances gives bit-identical estimates in
/// both. Memory is about 4 MaxMics MaxFft bytes of frame rings (they hold the spectra during an
/// analysis) plus, per pair, 8 MaxBandBins bytes of averaged cross-spectrum and 8 (MaxLag + 10)
/// bytes of correlation: BearingEstimator (host default, any supported config) is 38.8 KB,
/// CompactBearingEstimator (the default config's capacities, bearing_capacity.hpp) 18 KB.
/// Instantiated in bearing_estimator.cpp for those two; other capacities need a line there.
/// Cost: about 30 instructions per sample frame (4 microphones) plus about 0.38 M per analysed
/// frame (4 microphones, 512-point FFT) on a Cortex-M4.
template <int MaxFft = kMaxFftSize, int MaxMics = kMaxMics, int MaxBandBins = kMaxBandBins, int MaxLag = kMaxLagSamples>
class BasicBearingEstimator {
    static_assert(MaxFft >= 64 && MaxFft <= kMaxFftSize && (MaxFft & (MaxFft - 1)) == 0,
                  "MaxFft: a power of two from 64 to kMaxFftSize");
    static_assert(MaxMics >= 2 && MaxMics <= kMaxMics, "MaxMics: 2 to kMaxMics");
    static_assert(MaxBandBins >= 4, "MaxBandBins: at least the smallest band (4 bins)");
    static_assert(MaxLag >= 2, "MaxLag: at least ceil(delay) + 1 of the closest pair");

public:
    /// Pairs the capacity holds: 1, 3 or 6.
    [[nodiscard]] static constexpr int maxPairs() { return MaxMics * (MaxMics - 1) / 2; }
    /// The GCC-PHAT of one pair, at this estimator's capacities.
    using Gcc = BasicGccPhat<MaxBandBins, MaxLag>;

    explicit BasicBearingEstimator(const BearingConfig& config = {});
    /// Forgets the stream and every average; the configuration stays.
    void reset();

    /// frames interleaved frames of `channels` samples each; int16 is scaled by 1/32768.
    void process(const std::int16_t* interleaved, int frames, int channels);
    void process(const float* interleaved, int frames, int channels);
    /// Frames that never arrived: time advances, a frame they fall in is skipped.
    void noteMissing(int frames);

    [[nodiscard]] const BearingEstimate& estimate() const { return estimate_; }
    /// False if the config had to be changed, or the geometry cannot be used.
    [[nodiscard]] bool valid() const { return valid_; }
    /// False when the geometry cannot be used: no estimate is ever made.
    [[nodiscard]] bool usable() const { return usable_; }

    [[nodiscard]] int micCount() const { return mics_; }
    [[nodiscard]] int pairCount() const { return pairs_; }
    [[nodiscard]] int sampleRateHz() const { return rateHz_; }
    [[nodiscard]] int hopSamples() const { return hop_; }  ///< the update interval [samples]
    [[nodiscard]] int frameSamples() const { return frame_; }
    [[nodiscard]] int fftSize() const { return fft_.size(); }
    [[nodiscard]] int gridSize() const { return gridSize_; }
    [[nodiscard]] float forgettingFactor() const { return lambda_; }
    [[nodiscard]] SpectralBand band() const { return band_; }
    [[nodiscard]] std::uint32_t skippedFrames() const { return skippedFrames_; }
    [[nodiscard]] std::uint32_t rejectedCalls() const { return rejectedCalls_; }

    /// Pairs in lexicographic order of their microphones: (0,1), (0,2), ..., (1,2), ...
    [[nodiscard]] int pairMicA(int pair) const;
    [[nodiscard]] int pairMicB(int pair) const;
    /// The pair's GCC-PHAT (its correlation as of the last estimate).
    [[nodiscard]] const Gcc& pair(int pair) const;
    /// Lag of the pair's own correlation peak at the last estimate [samples]: d_a - d_b.
    [[nodiscard]] float pairDelaySamples(int pair) const;
    /// The far-field delay d_a - d_b of the pair for a source at bearingRad [samples].
    [[nodiscard]] float expectedDelaySamples(int pair, float bearingRad) const;
    /// Steered response P at the last estimate's bearing, and its ratio to the mean sidelobe RMS.
    [[nodiscard]] float steeredPower() const { return steeredPower_; }
    [[nodiscard]] float peakToSidelobe() const { return peakToSidelobe_; }

private:
    template <class Sample>
    void run(const Sample* interleaved, int frames, int channels);
    template <class Sample>
    void capture(const Sample* interleaved, int n, int channels);
    [[nodiscard]] int untilEvent(int available) const;
    void advance(int n);
    void endBlock();
    void takeFrame();
    void skipFrame();
    void analyse();
    void steer();
    void updateConfidence();
    void forget();
    [[nodiscard]] float steeredAccurate(float cosTheta, float sinTheta) const;
    void configureGeometry(const BearingConfig& config);

    std::array<std::array<float, MaxFft>, MaxMics> buffers_{};  // frame samples, then spectra
    std::array<Gcc, maxPairs()> gcc_{};
    std::array<std::uint8_t, maxPairs()> pairA_{};
    std::array<std::uint8_t, maxPairs()> pairB_{};
    std::array<float, maxPairs()> delayX_{};  // tau_p = delayX cos(theta) + delayY sin(theta) [samples]
    std::array<float, maxPairs()> delayY_{};
    std::array<float, maxPairs()> pairDelay_{};
    std::array<float, maxPairs()> pairPeak_{};
    std::array<float, maxPairs()> pairAtBearing_{};
    BearingEstimate estimate_{};
    RealFft fft_{};
    SpectralBand band_{};
    std::uint32_t skippedFrames_ = 0;
    std::uint32_t rejectedCalls_ = 0;
    float lambda_ = 0.0f;
    float speedMps_ = 343.0f;
    float psrLow_ = 4.0f;
    float psrHigh_ = 8.0f;
    float axisRad_ = 0.0f;  // linear arrays: direction from mic 0 along the array
    float steeredPower_ = 0.0f;
    float peakToSidelobe_ = 0.0f;
    float shapeConfidence_ = 0.0f;  // peak and agreement terms of the last estimate
    int rateHz_ = 16000;
    int mics_ = 2;
    int pairs_ = 1;
    int frame_ = 512;
    int hop_ = 2048;
    int gridSize_ = 256;
    float blockEnergy_ = 0.0f;  // onset detector: this block's energy, the running mean of blocks
    float slowEnergy_ = 0.0f;
    float previous_ = 0.0f;  // last channel-0 sample (first difference)
    int ringPos_ = 0;        // next write position in the per-channel rings (buffers_)
    int filled_ = 0;         // samples in the rings since the last frame, up to frameSamples
    int badLeft_ = 0;        // samples until no invalid or missing sample is in the rings
    int blockFill_ = 0;
    int sinceStart_ = 0;      // samples of the current interval
    int freezeIn_ = 0;        // samples until the triggered frame is complete (0: none pending)
    int onsetPre_ = 192;      // samples of the frame before an onset
    bool triggered_ = false;  // an onset was found this interval
    bool taken_ = false;      // this interval's frame has been analysed (or skipped)
    bool linear_ = false;
    bool usable_ = false;
    bool valid_ = true;
};

/// Capacities for every supported config: 4 microphones, FFTs up to 1024 points (38.8 KB).
using BearingEstimator = BasicBearingEstimator<>;
/// Capacities of the default config (bearing_capacity.hpp): 4 microphones, FFTs up to 512
/// points, bands up to 177 bins, pairs up to 0.32 m apart at 16 kHz (18 KB). Same estimates
/// as BearingEstimator for every config it fits.
using CompactBearingEstimator =
    BasicBearingEstimator<kCompactFftSize, kCompactMics, kCompactBandBins, kCompactLagSamples>;

extern template class BasicBearingEstimator<>;
extern template class BasicBearingEstimator<kCompactFftSize, kCompactMics, kCompactBandBins, kCompactLagSamples>;

}  // namespace earshot::audio
