// SPDX-License-Identifier: MIT
// GCC-PHAT of one pair: the averaged PHAT cross-spectrum, one inverse FFT to the lags near 0,
// and the interpolation kernels that read it between samples.
#include "earshot/audio/gcc_phat.hpp"

#include <cmath>
#include <cstddef>

#include "earshot/audio/parabolic_vertex.hpp"
#include "earshot/audio/unit_circle.hpp"

namespace earshot::audio {

namespace {

// Band-limited interpolation kernel: sinc(x) times a Kaiser window (beta 5, radius 8) over 16
// taps at x = t - f, t = -7..8, tabulated for 33 fractions f = j / 32 and read with linear
// interpolation between fractions. Within 0.5 % of an ideal delay up to 0.8 Nyquist (the band
// edge the estimator allows); computed in double at compile time.
constexpr int kTaps = 16;
constexpr int kTapsBefore = 7;  // taps at t < 0
constexpr int kPhases = 32;
constexpr double kKaiserBeta = 5.0;
constexpr double kKaiserRadius = 8.0;

constexpr double sqrtDouble(double x) {
    if (!(x > 0.0)) {
        return 0.0;
    }
    double r = x > 1.0 ? x : 1.0;
    for (int i = 0; i < 64; ++i) {
        r = 0.5 * (r + x / r);
    }
    return r;
}

constexpr double besselI0(double x) {
    double term = 1.0;
    double sum = 1.0;
    for (int k = 1; k <= 40; ++k) {
        const double q = x / (2.0 * static_cast<double>(k));
        term *= q * q;
        sum += term;
    }
    return sum;
}

constexpr double kaiserSinc(double x) {
    const double u = x / kKaiserRadius;
    if (u * u > 1.0) {
        return 0.0;
    }
    const double sinc = x == 0.0 ? 1.0 : detail::sinDouble(detail::kPiDouble * x) / (detail::kPiDouble * x);
    return sinc * besselI0(kKaiserBeta * sqrtDouble(1.0 - u * u)) / besselI0(kKaiserBeta);
}

constexpr std::size_t kKernelSize = std::size_t{kPhases + 1} * kTaps;

constexpr std::array<float, kKernelSize> makeKernel() {
    std::array<float, kKernelSize> h{};
    for (int j = 0; j <= kPhases; ++j) {
        const double f = static_cast<double>(j) / static_cast<double>(kPhases);
        for (int t = 0; t < kTaps; ++t) {
            const int index = j * kTaps + t;
            h[static_cast<std::size_t>(index)] =
                static_cast<float>(kaiserSinc(static_cast<double>(t - kTapsBefore) - f));
        }
    }
    return h;
}

constexpr std::array<float, kKernelSize> kKernel = makeKernel();

constexpr float kTinyMagnitude2 = 1.0e-30f;  // |X_a X_b|^2 below this: no phase to keep
constexpr float kTinyWeight = 1.0e-12f;

int minInt(int a, int b) { return a < b ? a : b; }

}  // namespace

template <int MaxBandBins, int MaxLag>
void BasicGccPhat<MaxBandBins, MaxLag>::configure(const SpectralBand& band, int maxLagSamples) {
    const int n = band.fftSize;
    band_.fftSize = (n >= kMinFftSize && n <= kMaxFftSize && (n & (n - 1)) == 0) ? n : kMaxFftSize;
    const int half = band_.fftSize / 2;
    band_.firstBin = band.firstBin < 1 ? 1 : (band.firstBin > half - 1 ? half - 1 : band.firstBin);
    band_.lastBin =
        band.lastBin < band_.firstBin ? band_.firstBin : (band.lastBin > half - 1 ? half - 1 : band.lastBin);
    if (band_.bins() > MaxBandBins) {
        band_.lastBin = band_.firstBin + MaxBandBins - 1;
    }
    int lagLimit = band_.fftSize / 4 - kHalo;
    lagLimit = lagLimit > MaxLag ? MaxLag : (lagLimit < 1 ? 1 : lagLimit);
    maxLag_ = maxLagSamples < 1 ? 1 : (maxLagSamples > lagLimit ? lagLimit : maxLagSamples);
    window_ = maxLag_ + kHalo;
    reset();
}

template <int MaxBandBins, int MaxLag>
void BasicGccPhat<MaxBandBins, MaxLag>::reset() {
    cross_.fill(0.0f);
    lags_.fill(0.0f);
    weight_ = 0.0f;
    sidelobeRms_ = 0.0f;
}

template <int MaxBandBins, int MaxLag>
void BasicGccPhat<MaxBandBins, MaxLag>::accumulate(const float* spectrumA, const float* spectrumB, float lambda) {
    const float gain = 1.0f - lambda;
    const int bins = band_.bins();
    const float* a = spectrumA + std::ptrdiff_t{2} * band_.firstBin;
    const float* b = spectrumB + std::ptrdiff_t{2} * band_.firstBin;
    float* g = cross_.data();
    for (std::ptrdiff_t i = 0; i < bins; ++i) {
        const float ar = a[2 * i];
        const float ai = a[2 * i + 1];
        const float br = b[2 * i];
        const float bi = b[2 * i + 1];
        const float cr = ar * br + ai * bi;  // X_a conj(X_b)
        const float ci = ai * br - ar * bi;
        const float m2 = cr * cr + ci * ci;
        const float s = m2 > kTinyMagnitude2 ? gain / std::sqrt(m2) : 0.0f;
        g[2 * i] = lambda * g[2 * i] + s * cr;
        g[2 * i + 1] = lambda * g[2 * i + 1] + s * ci;
    }
    weight_ = lambda * weight_ + gain;
}

template <int MaxBandBins, int MaxLag>
void BasicGccPhat<MaxBandBins, MaxLag>::age(float lambda) {
    const int values = 2 * band_.bins();
    for (int i = 0; i < values; ++i) {
        cross_[static_cast<std::size_t>(i)] *= lambda;
    }
    weight_ *= lambda;
}

template <int MaxBandBins, int MaxLag>
void BasicGccPhat<MaxBandBins, MaxLag>::correlate(const RealFft& fft, float* work) {
    const int n = band_.fftSize;
    lags_.fill(0.0f);
    sidelobeRms_ = 0.0f;
    if (fft.size() != n || !(weight_ > kTinyWeight)) {
        return;
    }
    // The band's bins; every other entry of the packed spectrum (DC and Nyquist included) is 0.
    const int first = 2 * band_.firstBin;
    const int end = 2 * (band_.lastBin + 1);
    for (int i = 0; i < first; ++i) {
        work[i] = 0.0f;
    }
    for (int i = first; i < end; ++i) {
        work[i] = cross_[static_cast<std::size_t>(i - first)];
    }
    for (int i = end; i < n; ++i) {
        work[i] = 0.0f;
    }
    fft.inverse(work);
    // inverse() returns (1/N) sum_k G_k e^{+i w_k tau} over the full (Hermitian) spectrum,
    // i.e. (2/N) sum over the band of Re(...): N / (2 K weight) makes it the normalised r.
    const float scale = static_cast<float>(n) / (2.0f * static_cast<float>(band_.bins()) * weight_);
    for (int tau = -window_; tau <= window_; ++tau) {
        const int index = tau + window_;
        lags_[static_cast<std::size_t>(index)] = work[(tau + n) & (n - 1)] * scale;
    }
    const int side = minInt(kSidelobeLags, n / 2 - 1 - window_);
    float sum2 = 0.0f;
    for (int i = window_ + 1; i <= window_ + side; ++i) {
        const float right = work[i];
        const float left = work[n - i];
        sum2 += right * right + left * left;
    }
    sidelobeRms_ = side > 0 ? std::sqrt(sum2 / static_cast<float>(2 * side)) * scale : 0.0f;
}

template <int MaxBandBins, int MaxLag>
float BasicGccPhat<MaxBandBins, MaxLag>::at(int lag) const {
    if (lag < -window_ || lag > window_) {
        return 0.0f;
    }
    const int index = lag + window_;
    return lags_[static_cast<std::size_t>(index)];
}

template <int MaxBandBins, int MaxLag>
float BasicGccPhat<MaxBandBins, MaxLag>::interpolate(float lag) const {
    const float limit = static_cast<float>(maxLag_ + 1);
    if (!(lag >= -limit && lag <= limit)) {  // also NaN
        return 0.0f;
    }
    const float pos = lag + static_cast<float>(window_);  // >= kHalo - 1: every tap is stored
    const int base = static_cast<int>(pos);
    const float phase = (pos - static_cast<float>(base)) * static_cast<float>(kPhases);
    int j = static_cast<int>(phase);
    j = j >= kPhases ? kPhases - 1 : j;
    const float a = phase - static_cast<float>(j);
    const float* h0 = kKernel.data() + static_cast<std::ptrdiff_t>(j) * kTaps;
    const float* h1 = h0 + kTaps;
    const float* r = lags_.data() + (base - kTapsBefore);
    float v0 = 0.0f;
    float v1 = 0.0f;
    for (int t = 0; t < kTaps; ++t) {
        v0 += h0[t] * r[t];
        v1 += h1[t] * r[t];
    }
    return v0 + a * (v1 - v0);
}

template <int MaxBandBins, int MaxLag>
typename BasicGccPhat<MaxBandBins, MaxLag>::Peak BasicGccPhat<MaxBandBins, MaxLag>::peak() const {
    int best = -maxLag_;
    float bestValue = at(best);
    for (int lag = -maxLag_ + 1; lag <= maxLag_; ++lag) {
        const int index = lag + window_;
        const float v = lags_[static_cast<std::size_t>(index)];
        if (v > bestValue) {
            bestValue = v;
            best = lag;
        }
    }
    float center = static_cast<float>(best);
    float y0 = bestValue;
    for (const float h : {0.5f, 0.125f}) {
        const float ym = interpolate(center - h);
        const float yp = interpolate(center + h);
        center += parabolicVertexOffset(ym, y0, yp, h);
        y0 = interpolate(center);
    }
    const float limit = static_cast<float>(maxLag_);
    center = center > limit ? limit : (center < -limit ? -limit : center);
    return Peak{center, interpolate(center)};
}

template class BasicGccPhat<>;
template class BasicGccPhat<kCompactBandBins, kCompactLagSamples>;

}  // namespace earshot::audio
