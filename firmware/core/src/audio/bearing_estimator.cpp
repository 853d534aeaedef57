// SPDX-License-Identifier: MIT
// Bearing from 2-4 microphones: framing of the interleaved stream, FFTs, GCC-PHAT per pair and
// the steered search over azimuth.
#include "earshot/audio/bearing_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "earshot/audio/config_check.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/parabolic_vertex.hpp"
#include "earshot/audio/unit_circle.hpp"
#include "earshot/math/scalar.hpp"

namespace earshot::audio {

namespace {

constexpr float kMinSpeedMps = 250.0f;
constexpr float kMaxSpeedMps = 450.0f;
constexpr int kMinFrameSamples = 64;
constexpr float kMaxIntervalS = 4.0f;
constexpr float kMaxForgetting = 0.999f;  // at most ~1000 frames in the average
constexpr float kMinPairDistanceM = 0.005f;
constexpr int kMinBandBins = 4;
constexpr float kForgetWeight = 0.02f;     // frame weight below which the average is forgotten
constexpr float kGridStepSamples = 0.75f;  // largest delay change of any pair between grid points
constexpr int kMinGridSize = 64;
constexpr int kMaxHillClimb = 4;
constexpr float kTiny = 1.0e-20f;
// Half of the delay difference between a source and its mirror, below which a nearly straight
// array counts as linear [samples].
constexpr float kLinearSamples = 0.25f;
// Onset detector: 32-sample blocks (2 ms at 16 kHz) of first-difference energy on channel 0;
// an onset is a block above 4 times (6 dB) the running mean of blocks (1/64 per block).
constexpr int kOnsetBlock = 32;
constexpr float kOnsetRatio = 4.0f;
constexpr float kSlowRate = 1.0f / 64.0f;

bool isPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

int minInt(int a, int b) { return a < b ? a : b; }

float ramp(float x, float lo, float hi) {
    if (!(x > lo)) {
        return 0.0f;
    }
    return x >= hi ? 1.0f : (x - lo) / (hi - lo);
}

/// cos and sin of a small angle (|x| <= 0.1) by Taylor series to x^7: below 1e-12, no libm.
void smallRotation(float x, float& c, float& s) {
    const float x2 = x * x;
    c = 1.0f - 0.5f * x2 * (1.0f - x2 / 12.0f * (1.0f - x2 / 30.0f));
    s = x * (1.0f - x2 / 6.0f * (1.0f - x2 / 20.0f * (1.0f - x2 / 42.0f)));
}

template <class Sample>
[[gnu::always_inline]] inline float toFloat(Sample x) {
    if constexpr (std::is_same_v<Sample, float>) {
        return x;
    } else {
        return static_cast<float>(x) * kInt16Scale;
    }
}

}  // namespace

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::BasicBearingEstimator(const BearingConfig& config) {
    using detail::clampCount;
    using detail::finiteOr;
    const BearingConfig defaults;
    rateHz_ = clampCount(config.sampleRateHz, kMinSampleRateHz, kMaxSampleRateHz, valid_);
    const float rate = static_cast<float>(rateHz_);
    mics_ = clampCount(config.micCount, 2, MaxMics, valid_);
    pairs_ = mics_ * (mics_ - 1) / 2;
    speedMps_ = finiteOr(config.speedOfSoundMps, defaults.speedOfSoundMps, valid_);
    if (!(speedMps_ >= kMinSpeedMps && speedMps_ <= kMaxSpeedMps)) {
        speedMps_ = defaults.speedOfSoundMps;
        valid_ = false;
    }
    frame_ = config.frameSamples;
    if (!isPowerOfTwo(frame_) || frame_ < kMinFrameSamples || frame_ > MaxFft) {
        frame_ = minInt(defaults.frameSamples, MaxFft);
        valid_ = false;
    }
    onsetPre_ = 3 * frame_ / 8;
    int n = config.fftSize;
    if (!isPowerOfTwo(n) || n < frame_ || n > MaxFft) {
        n = frame_;
        valid_ = false;
    }
    (void)fft_.setSize(n);  // a power of two in [64, MaxFft] by now

    // Interval: whole samples, from one frame to kMaxIntervalS.
    const float interval = finiteOr(config.updateIntervalMs, defaults.updateIntervalMs, valid_) * rate / 1000.0f;
    const float intervalMax = kMaxIntervalS * rate;
    if (!(interval >= static_cast<float>(frame_) && interval <= intervalMax)) {
        valid_ = false;
    }
    hop_ = static_cast<int>(std::lround(math::clampFinite(interval, static_cast<float>(frame_), intervalMax)));

    float averagingMs = finiteOr(config.averagingMs, defaults.averagingMs, valid_);
    if (!(averagingMs > 0.0f)) {
        averagingMs = defaults.averagingMs;
        valid_ = false;
    }
    lambda_ = math::expNeg(static_cast<float>(hop_) / (averagingMs * rate / 1000.0f));
    if (lambda_ > kMaxForgetting) {
        lambda_ = kMaxForgetting;
        valid_ = false;
    }

    // Band, in bins: [ceil(low), floor(high)], from bin 2 to 0.8 Nyquist and MaxBandBins.
    const float nyquist = 0.5f * rate;
    float low = finiteOr(config.bandLowHz, defaults.bandLowHz, valid_);
    float high = finiteOr(config.bandHighHz, defaults.bandHighHz, valid_);
    if (!(low >= 0.0f && high > low && low < nyquist)) {
        low = defaults.bandLowHz;
        high = defaults.bandHighHz;
        valid_ = false;
    }
    const BandBins bins = bearingBand(n, rate, low, high);
    int first = bins.firstBin;
    int last = bins.lastBin;
    if (last - first + 1 < kMinBandBins) {
        first = detail::kMinBandFirstBin;
        last = static_cast<int>(detail::kMaxBandNyquist * (0.5f * static_cast<float>(n)));
        valid_ = false;
    }
    if (last - first + 1 > MaxBandBins) {
        last = first + MaxBandBins - 1;
        valid_ = false;
    }
    band_ = SpectralBand{n, first, last};

    psrLow_ = finiteOr(config.psrLow, defaults.psrLow, valid_);
    psrHigh_ = finiteOr(config.psrHigh, defaults.psrHigh, valid_);
    if (!(psrLow_ >= 0.0f && psrHigh_ > psrLow_)) {
        psrLow_ = defaults.psrLow;
        psrHigh_ = defaults.psrHigh;
        valid_ = false;
    }
    configureGeometry(config);
    reset();
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::configureGeometry(const BearingConfig& config) {
    usable_ = true;
    const float rate = static_cast<float>(rateHz_);
    for (int i = 0; i < mics_; ++i) {
        const MicPosition& m = config.mics[static_cast<std::size_t>(i)];
        usable_ = usable_ && math::isFinite(m.xM) && math::isFinite(m.yM) && std::fabs(m.xM) < 100.0f &&
                  std::fabs(m.yM) < 100.0f;
    }
    if (!usable_) {
        valid_ = false;
        return;
    }
    float maxDelay = 0.0f;
    int p = 0;
    for (int a = 0; a < mics_; ++a) {
        for (int b = a + 1; b < mics_; ++b) {
            const MicPosition& ma = config.mics[static_cast<std::size_t>(a)];
            const MicPosition& mb = config.mics[static_cast<std::size_t>(b)];
            const float dx = ma.xM - mb.xM;
            const float dy = ma.yM - mb.yM;
            const float distance = std::sqrt(dx * dx + dy * dy);
            const float delay = distance * rate / speedMps_;
            const int maxLag = static_cast<int>(std::ceil(delay)) + 1;
            if (!(distance >= kMinPairDistanceM) || maxLag > MaxLag || maxLag + Gcc::kHalo > fft_.size() / 4) {
                usable_ = false;
            }
            const auto ip = static_cast<std::size_t>(p);
            pairA_[ip] = static_cast<std::uint8_t>(a);
            pairB_[ip] = static_cast<std::uint8_t>(b);
            // A plane wave from direction u reaches position q at -(q . u) / c: d_a - d_b = -(a - b) . u / c.
            delayX_[ip] = -dx * rate / speedMps_;
            delayY_[ip] = -dy * rate / speedMps_;
            gcc_[ip].configure(band_, maxLag);
            maxDelay = delay > maxDelay ? delay : maxDelay;
            ++p;
        }
    }
    if (!usable_) {
        valid_ = false;
        return;
    }
    gridSize_ = kMinGridSize;
    while (gridSize_ < kTurnSteps && math::kTwoPi / static_cast<float>(gridSize_) * maxDelay > kGridStepSamples) {
        gridSize_ *= 2;
    }
    // Linear array: every microphone within kLinearSamples of travel of the line from mic 0 to
    // the one farthest from it. The mirror of a source about that line then changes no delay by
    // more than twice that.
    const MicPosition& m0 = config.mics[0];
    int far = 1;
    float farDistance2 = 0.0f;
    for (int i = 1; i < mics_; ++i) {
        const MicPosition& m = config.mics[static_cast<std::size_t>(i)];
        const float d2 = (m.xM - m0.xM) * (m.xM - m0.xM) + (m.yM - m0.yM) * (m.yM - m0.yM);
        if (d2 > farDistance2) {
            farDistance2 = d2;
            far = i;
        }
    }
    const MicPosition& mf = config.mics[static_cast<std::size_t>(far)];
    const float ex = (mf.xM - m0.xM) / std::sqrt(farDistance2);
    const float ey = (mf.yM - m0.yM) / std::sqrt(farDistance2);
    float maxOffLine = 0.0f;
    for (int i = 1; i < mics_; ++i) {
        const MicPosition& m = config.mics[static_cast<std::size_t>(i)];
        const float off = std::fabs((m.xM - m0.xM) * ey - (m.yM - m0.yM) * ex);
        maxOffLine = off > maxOffLine ? off : maxOffLine;
    }
    linear_ = maxOffLine * rate / speedMps_ < kLinearSamples;
    axisRad_ = std::atan2(ey, ex);  // once, at configuration
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::reset() {
    for (Gcc& g : gcc_) {
        g.reset();
    }
    estimate_ = BearingEstimate{};
    pairDelay_.fill(0.0f);
    pairPeak_.fill(0.0f);
    pairAtBearing_.fill(0.0f);
    skippedFrames_ = 0;
    rejectedCalls_ = 0;
    steeredPower_ = 0.0f;
    peakToSidelobe_ = 0.0f;
    shapeConfidence_ = 0.0f;
    blockEnergy_ = 0.0f;
    slowEnergy_ = 0.0f;
    previous_ = 0.0f;
    ringPos_ = 0;
    filled_ = 0;
    badLeft_ = 0;
    blockFill_ = 0;
    sinceStart_ = 0;
    freezeIn_ = 0;
    triggered_ = false;
    taken_ = false;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::process(const std::int16_t* interleaved, int frames,
                                                                          int channels) {
    run(interleaved, frames, channels);
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::process(const float* interleaved, int frames,
                                                                          int channels) {
    run(interleaved, frames, channels);
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
template <class Sample>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::run(const Sample* interleaved, int frames,
                                                                      int channels) {
    if (!usable_ || interleaved == nullptr || frames <= 0) {
        return;
    }
    if (channels != mics_) {
        if (rejectedCalls_ < UINT32_MAX) {
            ++rejectedCalls_;
        }
        noteMissing(frames);
        return;
    }
    int i = 0;
    while (i < frames) {
        const int n = untilEvent(frames - i);
        capture(interleaved + static_cast<std::ptrdiff_t>(i) * channels, n, channels);
        i += n;
        advance(n);
    }
}

namespace {

/// One interleaved frame into the rings at index i; returns channel 0's sample. Every channel
/// is written by its own statement (the pack expansion), so -Os cannot leave a loop here.
template <class Sample, class Rings, int... C>
[[gnu::always_inline]] inline float storeFrame(const Sample* frame, Rings& rings, std::size_t i, bool& bad,
                                               std::integer_sequence<int, C...> /*channels*/) {
    const float x[] = {toFloat(frame[C])...};
    if constexpr (std::is_same_v<Sample, float>) {
        const bool anyBad = (... || !(x[C] <= kMaxAbsSample && x[C] >= -kMaxAbsSample));  // NaN, Inf or absurd
        if (anyBad) {
            bad = true;
            ((rings[C][i] = (x[C] <= kMaxAbsSample && x[C] >= -kMaxAbsSample) ? x[C] : 0.0f), ...);
            return rings[0][i];
        }
    }
    ((rings[C][i] = x[C]), ...);
    return x[0];
}

/// Copies n interleaved frames of Mics channels into the rings at pos, and sums the energy of
/// channel 0's first difference for the onset detector (a gentle high-pass that keeps rumble
/// from masking the blows' clicks). Returns the index of the last frame with an invalid sample
/// (float input: non-finite or beyond +-64, stored as 0), or -1.
template <int Mics, class Sample, class Rings>
int captureFrames(const Sample* in, int n, Rings& rings, int pos, float& previous, float& energy) {
    int lastBad = -1;
    float prev = previous;
    float e = energy;
    for (int k = 0; k < n; ++k) {
        bool bad = false;
        const int index = pos + k;
        const float x0 = storeFrame(in + static_cast<std::ptrdiff_t>(k) * Mics, rings, static_cast<std::size_t>(index),
                                    bad, std::make_integer_sequence<int, Mics>{});
        lastBad = bad ? k : lastBad;
        const float d = x0 - prev;
        e += d * d;
        prev = x0;
    }
    previous = prev;
    energy = e;
    return lastBad;
}

}  // namespace

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
template <class Sample>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::capture(const Sample* interleaved, int n,
                                                                          int channels) {
    (void)channels;  // == mics_ (checked by run)
    int lastBad = -1;
    switch (mics_) {
        case 2: lastBad = captureFrames<2>(interleaved, n, buffers_, ringPos_, previous_, blockEnergy_); break;
        case 3:  // mics_ <= MaxMics: no 3 when MaxMics is 2
            lastBad =
                captureFrames<(MaxMics < 3 ? MaxMics : 3)>(interleaved, n, buffers_, ringPos_, previous_, blockEnergy_);
            break;
        default: lastBad = captureFrames<MaxMics>(interleaved, n, buffers_, ringPos_, previous_, blockEnergy_); break;
    }
    badLeft_ = badLeft_ > n ? badLeft_ - n : 0;
    if (lastBad >= 0) {
        const int left = frame_ - (n - 1 - lastBad);  // samples until it leaves the ring
        badLeft_ = left > badLeft_ ? left : badLeft_;
    }
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
int BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::untilEvent(int available) const {
    int n = minInt(available, kOnsetBlock - blockFill_);
    n = minInt(n, frame_ - ringPos_);
    n = minInt(n, hop_ - sinceStart_);
    return freezeIn_ > 0 ? minInt(n, freezeIn_) : n;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::advance(int n) {
    ringPos_ = (ringPos_ + n) & (frame_ - 1);
    filled_ = minInt(frame_, filled_ + n);
    blockFill_ += n;
    sinceStart_ += n;
    if (freezeIn_ > 0) {
        freezeIn_ -= n;
        if (freezeIn_ == 0) {
            takeFrame();
        }
    }
    if (blockFill_ == kOnsetBlock) {
        endBlock();
    }
    if (sinceStart_ == hop_) {
        if (!taken_) {
            takeFrame();  // no onset this interval: its last frame (a steady source)
        }
        sinceStart_ = 0;
        triggered_ = false;
        taken_ = false;
    }
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::endBlock() {
    const float e = blockEnergy_;
    blockEnergy_ = 0.0f;
    blockFill_ = 0;
    if (!triggered_ && !taken_ && e > kOnsetRatio * slowEnergy_ + kTiny) {
        // Onset: the frame ends frame - pre samples after the block began, so the blow sits
        // early in the window's main lobe. Only if the frame completes in this interval, from a
        // full ring without invalid samples (else the interval's last frame may still be clean).
        const int wait = frame_ - onsetPre_ - kOnsetBlock;
        if (sinceStart_ + wait <= hop_ && filled_ + wait >= frame_ && badLeft_ <= wait) {
            triggered_ = true;
            if (wait == 0) {
                takeFrame();
            } else {
                freezeIn_ = wait;
            }
        }
    }
    slowEnergy_ += kSlowRate * (e - slowEnergy_);
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::noteMissing(int frames) {
    if (!usable_ || frames <= 0) {
        return;
    }
    int left = frames;
    while (left > 0) {
        // Everything forgotten and nothing pending: whole intervals only count, in constant
        // time (each one's frame would be skipped). The onset detector starts afresh.
        if (!estimate_.valid && gcc_[0].weight() == 0.0f && sinceStart_ == 0 && freezeIn_ == 0 && left >= hop_) {
            const int whole = left / hop_;
            const std::uint32_t room = UINT32_MAX - skippedFrames_;
            skippedFrames_ += static_cast<std::uint32_t>(whole) < room ? static_cast<std::uint32_t>(whole) : room;
            left -= whole * hop_;
            ringPos_ = static_cast<int>(
                (static_cast<std::int64_t>(ringPos_) + static_cast<std::int64_t>(whole) * hop_) & (frame_ - 1));
            filled_ = frame_;
            badLeft_ = frame_;
            blockEnergy_ = 0.0f;
            slowEnergy_ = 0.0f;
            previous_ = 0.0f;
            blockFill_ = static_cast<int>(
                (static_cast<std::int64_t>(blockFill_) + static_cast<std::int64_t>(whole) * hop_) % kOnsetBlock);
            continue;
        }
        const int n = untilEvent(left);
        badLeft_ = frame_;  // the ring now spans a gap
        left -= n;
        advance(n);
    }
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::takeFrame() {
    taken_ = true;
    freezeIn_ = 0;
    if (filled_ >= frame_ && badLeft_ == 0) {
        analyse();
    } else {
        skipFrame();
    }
    filled_ = 0;  // the buffers now hold spectra
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::skipFrame() {
    if (skippedFrames_ < UINT32_MAX) {
        ++skippedFrames_;
    }
    for (int p = 0; p < pairs_; ++p) {
        gcc_[static_cast<std::size_t>(p)].age(lambda_);
    }
    if (gcc_[0].weight() < kForgetWeight) {
        forget();
    } else {
        updateConfidence();
    }
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::forget() {
    for (Gcc& g : gcc_) {
        g.reset();
    }
    estimate_.valid = false;
    estimate_.confidence = 0.0f;
    shapeConfidence_ = 0.0f;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::analyse() {
    const int n = fft_.size();
    const int half = frame_ / 2;
    const int step = 2 * (kTurnSteps / frame_);  // cos(2 pi j / frame) = kHalfTurn[j * step]
    for (int c = 0; c < mics_; ++c) {
        float* x = buffers_[static_cast<std::size_t>(c)].data();
        std::rotate(x, x + ringPos_, x + frame_);  // oldest sample first
        // Hann: 0.5 - 0.5 cos(2 pi j / F); the second half uses cos(a + pi) = -cos(a).
        for (int j = 0; j < half; ++j) {
            const float cj = kHalfTurn[static_cast<std::size_t>(j) * static_cast<std::size_t>(step)];
            x[j] *= 0.5f - 0.5f * cj;
            x[j + half] *= 0.5f + 0.5f * cj;
        }
        for (int j = frame_; j < n; ++j) {
            x[j] = 0.0f;
        }
        fft_.forward(x);
    }
    for (int p = 0; p < pairs_; ++p) {
        const auto ip = static_cast<std::size_t>(p);
        gcc_[ip].accumulate(buffers_[pairA_[ip]].data(), buffers_[pairB_[ip]].data(), lambda_);
    }
    // The spectra are no longer needed: buffer 0 is the inverse FFTs' work space.
    for (int p = 0; p < pairs_; ++p) {
        const auto ip = static_cast<std::size_t>(p);
        gcc_[ip].correlate(fft_, buffers_[0].data());
        const typename Gcc::Peak peak = gcc_[ip].peak();
        pairDelay_[ip] = peak.lagSamples;
        pairPeak_[ip] = peak.value;
    }
    steer();

    // Peak over sidelobes, and how well each pair's value at the bearing matches its own peak.
    float sidelobe = 0.0f;
    float agreement = 0.0f;
    for (int p = 0; p < pairs_; ++p) {
        const auto ip = static_cast<std::size_t>(p);
        sidelobe += gcc_[ip].sidelobeRms();
        if (pairPeak_[ip] > kTiny) {
            agreement += math::clampFinite(pairAtBearing_[ip] / pairPeak_[ip], 0.0f, 1.0f);
        }
    }
    const float count = static_cast<float>(pairs_);
    sidelobe /= count;
    agreement /= count;
    peakToSidelobe_ = sidelobe > kTiny ? steeredPower_ / sidelobe : 0.0f;
    shapeConfidence_ = ramp(peakToSidelobe_, psrLow_, psrHigh_) * agreement;
    if (estimate_.updates < UINT32_MAX) {
        ++estimate_.updates;
    }
    estimate_.valid = true;
    updateConfidence();
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
float BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::steeredAccurate(float cosTheta,
                                                                                   float sinTheta) const {
    float sum = 0.0f;
    for (int p = 0; p < pairs_; ++p) {
        const auto ip = static_cast<std::size_t>(p);
        sum += gcc_[ip].interpolate(delayX_[ip] * cosTheta + delayY_[ip] * sinTheta);
    }
    return sum / static_cast<float>(pairs_);
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::steer() {
    const int stride = kTurnSteps / gridSize_;
    // Coarse: every grid azimuth, cubic interpolation.
    float best = 0.0f;
    int bestG = 0;
    for (int g = 0; g < gridSize_; ++g) {
        const float c = cosTurn(g * stride);
        const float s = sinTurn(g * stride);
        float sum = 0.0f;
        for (int p = 0; p < pairs_; ++p) {
            const auto ip = static_cast<std::size_t>(p);
            sum += gcc_[ip].interpolateCubic(delayX_[ip] * c + delayY_[ip] * s);
        }
        if (g == 0 || sum > best) {
            best = sum;
            bestG = g;
        }
    }
    // Fine: band-limited interpolation; a short hill climb on the grid, then two parabolic
    // steps (a grid step apart, then a quarter of one).
    auto power = [this, stride](int g, float offset) {
        float c = 0.0f;
        float s = 0.0f;
        smallRotation(offset, c, s);
        const float cg = cosTurn(g * stride);
        const float sg = sinTurn(g * stride);
        return steeredAccurate(cg * c - sg * s, sg * c + cg * s);
    };
    const float step = math::kTwoPi / static_cast<float>(gridSize_);
    int g = bestG;
    float p0 = power(g, 0.0f);
    float pm = power(g - 1, 0.0f);
    float pp = power(g + 1, 0.0f);
    for (int move = 0; move < kMaxHillClimb; ++move) {
        if (pp > p0 && pp >= pm) {
            pm = p0;
            p0 = pp;
            ++g;
            pp = power(g + 1, 0.0f);
        } else if (pm > p0) {
            pp = p0;
            p0 = pm;
            --g;
            pm = power(g - 1, 0.0f);
        } else {
            break;
        }
    }
    float offset = parabolicVertexOffset(pm, p0, pp, step);
    const float h = 0.25f * step;
    const float q0 = power(g, offset);
    offset += parabolicVertexOffset(power(g, offset - h), q0, power(g, offset + h), h);

    float c = 0.0f;
    float s = 0.0f;
    smallRotation(offset, c, s);
    const float cosTheta = cosTurn(g * stride) * c - sinTurn(g * stride) * s;
    const float sinTheta = sinTurn(g * stride) * c + cosTurn(g * stride) * s;
    float sum = 0.0f;
    for (int p = 0; p < pairs_; ++p) {
        const auto ip = static_cast<std::size_t>(p);
        pairAtBearing_[ip] = gcc_[ip].interpolate(delayX_[ip] * cosTheta + delayY_[ip] * sinTheta);
        sum += pairAtBearing_[ip];
    }
    steeredPower_ = sum / static_cast<float>(pairs_);

    const int gWrapped = ((g % gridSize_) + gridSize_) % gridSize_;
    float bearing = math::wrapAngle(static_cast<float>(gWrapped) * step + offset);
    float mirror = bearing;
    if (linear_) {
        mirror = math::wrapAngle(2.0f * axisRad_ - bearing);
        if (math::wrapAngle(bearing - axisRad_) < 0.0f) {
            const float t = bearing;
            bearing = mirror;
            mirror = t;
        }
    }
    estimate_.bearingRad = bearing;
    estimate_.mirrorBearingRad = mirror;
    estimate_.ambiguous = linear_;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
void BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::updateConfidence() {
    const float weight = gcc_[0].weight();
    const float support = weight >= 0.5f ? 1.0f : 2.0f * weight;
    const float confidence = shapeConfidence_ * support;
    estimate_.confidence = math::clampFinite(confidence, 0.0f, 1.0f);
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
int BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::pairMicA(int pair) const {
    return pair >= 0 && pair < pairs_ ? pairA_[static_cast<std::size_t>(pair)] : -1;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
int BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::pairMicB(int pair) const {
    return pair >= 0 && pair < pairs_ ? pairB_[static_cast<std::size_t>(pair)] : -1;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
const typename BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::Gcc&
BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::pair(int pair) const {
    return gcc_[static_cast<std::size_t>(pair >= 0 && pair < pairs_ ? pair : 0)];
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
float BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::pairDelaySamples(int pair) const {
    return pair >= 0 && pair < pairs_ ? pairDelay_[static_cast<std::size_t>(pair)] : 0.0f;
}

template <int MaxFft, int MaxMics, int MaxBandBins, int MaxLag>
float BasicBearingEstimator<MaxFft, MaxMics, MaxBandBins, MaxLag>::expectedDelaySamples(int pair,
                                                                                        float bearingRad) const {
    if (pair < 0 || pair >= pairs_ || !math::isFinite(bearingRad)) {
        return 0.0f;
    }
    const auto ip = static_cast<std::size_t>(pair);
    return delayX_[ip] * std::cos(bearingRad) + delayY_[ip] * std::sin(bearingRad);
}

template class BasicBearingEstimator<>;
template class BasicBearingEstimator<kCompactFftSize, kCompactMics, kCompactBandBins, kCompactLagSamples>;

}  // namespace earshot::audio
