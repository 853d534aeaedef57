// SPDX-License-Identifier: MIT
// Per frequency bin: the array's diffuse coherence matrix, its Cholesky factor L, and
// microphone spectra L w from independent spectra w; one inverse FFT per two microphones.
#include "sim/diffuse_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include "sim/complex_fft.hpp"
#include "sim/gaussian.hpp"

namespace sim {

namespace {

using Complex = std::complex<double>;
using Spectrum = std::vector<Complex>;  // bins 0..N/2 of a real sequence's spectrum
constexpr std::size_t kMaxMics = 8;
using Factor = std::array<double, kMaxMics * kMaxMics>;  // lower triangular, row-major

// Written out: std::complex's operator* checks for NaN and infinity, several times slower.
inline Complex mul(Complex a, Complex b) {
    return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

std::size_t nextPowerOfTwo(std::size_t n) {
    std::size_t p = 2;
    while (p < n) {
        p *= 2;
    }
    return p;
}

/// Cholesky factors of the coherence sinc(w d_ab / c) for every bin of an n-point spectrum.
/// The matrix is only semi-definite where the field is nearly fully coherent (low
/// frequencies): a pivot that rounding makes negative is taken as 0, and its column with it.
std::vector<Factor> diffuseFactors(const std::vector<Vec2>& mics, double speedMps, int rateHz, std::size_t n) {
    const std::size_t m = std::min(mics.size(), kMaxMics);
    Factor distance{};
    for (std::size_t i = 0; i < m; ++i) {
        for (std::size_t j = 0; j < i; ++j) {
            distance[i * kMaxMics + j] = std::hypot(mics[i].x - mics[j].x, mics[i].y - mics[j].y);
        }
    }
    std::vector<Factor> factors(n / 2 + 1);
    for (std::size_t b = 0; b <= n / 2; ++b) {
        const double k = 2.0 * M_PI * static_cast<double>(b) * rateHz / static_cast<double>(n) / speedMps;
        Factor g{};  // lower triangle and diagonal are all the factorisation reads
        for (std::size_t i = 0; i < m; ++i) {
            g[i * kMaxMics + i] = 1.0;
            for (std::size_t j = 0; j < i; ++j) {
                const double x = k * distance[i * kMaxMics + j];
                g[i * kMaxMics + j] = x == 0.0 ? 1.0 : std::sin(x) / x;
            }
        }
        Factor& l = factors[b];
        l.fill(0.0);
        for (std::size_t j = 0; j < m; ++j) {
            double pivot = g[j * kMaxMics + j];
            for (std::size_t p = 0; p < j; ++p) {
                pivot -= l[j * kMaxMics + p] * l[j * kMaxMics + p];
            }
            if (!(pivot > 1e-12)) {
                continue;  // column j stays 0
            }
            const double d = std::sqrt(pivot);
            l[j * kMaxMics + j] = d;
            for (std::size_t i = j + 1; i < m; ++i) {
                double v = g[i * kMaxMics + j];
                for (std::size_t p = 0; p < j; ++p) {
                    v -= l[i * kMaxMics + p] * l[j * kMaxMics + p];
                }
                l[i * kMaxMics + j] = v / d;
            }
        }
    }
    return factors;
}

/// out[i][b] = sum_j L_b[i][j] in[j][b] for bins [0, N/2); the Nyquist bin, whose phase a real
/// signal cannot carry, is 0.
std::vector<Spectrum> mix(const std::vector<Factor>& factors, const std::vector<Spectrum>& in) {
    const std::size_t m = in.size();
    const std::size_t bins = factors.size();
    std::vector<Spectrum> out(m, Spectrum(bins, Complex{}));
    for (std::size_t b = 0; b + 1 < bins; ++b) {
        const Factor& l = factors[b];
        for (std::size_t i = 0; i < m; ++i) {
            double re = 0.0;
            double im = 0.0;
            for (std::size_t j = 0; j <= i; ++j) {
                re += l[i * kMaxMics + j] * in[j][b].real();
                im += l[i * kMaxMics + j] * in[j][b].imag();
            }
            out[i][b] = {re, im};
        }
    }
    return out;
}

/// Half spectra of two real sequences (zero-padded to N) from one complex FFT.
void forwardPair(const ComplexFft& fft, const std::vector<double>& a, const std::vector<double>* b, Spectrum& specA,
                 Spectrum& specB, Spectrum& work) {
    const std::size_t n = fft.size();
    std::fill(work.begin(), work.end(), Complex{});
    for (std::size_t i = 0; i < a.size() && i < n; ++i) {
        work[i].real(a[i]);
    }
    if (b != nullptr) {
        for (std::size_t i = 0; i < b->size() && i < n; ++i) {
            work[i].imag((*b)[i]);
        }
    }
    fft.forward(work);
    specA.assign(n / 2 + 1, Complex{});
    specB.assign(n / 2 + 1, Complex{});
    for (std::size_t k = 0; k <= n / 2; ++k) {
        const Complex z = work[k];
        const Complex zc = std::conj(work[(n - k) & (n - 1)]);
        specA[k] = 0.5 * (z + zc);
        specB[k] = mul(Complex{0.0, -0.5}, z - zc);
    }
}

/// Two real sequences from their half spectra with one complex FFT: a in work's real parts, b
/// in its imaginary parts. DC and Nyquist must be real (their imaginary parts are dropped).
void inversePair(const ComplexFft& fft, const Spectrum& specA, const Spectrum* specB, Spectrum& work) {
    const std::size_t n = fft.size();
    const Complex i{0.0, 1.0};
    for (std::size_t k = 1; k < n / 2; ++k) {
        const Complex a = specA[k];
        const Complex b = specB != nullptr ? (*specB)[k] : Complex{};
        work[k] = a + mul(i, b);
        work[n - k] = std::conj(a) + mul(i, std::conj(b));
    }
    work[0] = {specA[0].real(), specB != nullptr ? (*specB)[0].real() : 0.0};
    work[n / 2] = {specA[n / 2].real(), specB != nullptr ? (*specB)[n / 2].real() : 0.0};
    fft.inverse(work);
}

Channels zeros(std::size_t mics, std::size_t samples) { return Channels(mics, std::vector<double>(samples, 0.0)); }

}  // namespace

std::vector<Channels> renderTails(const std::vector<const PointSource*>& sources,
                                  const std::vector<double>& directDelaysS, const std::vector<Vec2>& mics,
                                  const SiteAcoustics& acoustics, int rateHz, std::size_t samples, std::uint64_t seed) {
    const std::size_t micCount = std::min(mics.size(), kMaxMics);
    std::vector<Channels> out(sources.size(), zeros(mics.size(), samples));
    const double rate = static_cast<double>(rateHz);
    if (!(acoustics.criticalDistanceM > 0.0) || !(acoustics.rt60S > 0.0) || sources.empty() || micCount == 0) {
        return out;
    }
    const auto start = static_cast<std::size_t>(std::lround(std::max(0.0, acoustics.tailStartS) * rate));
    const auto decay = static_cast<std::size_t>(std::ceil(acoustics.rt60S * rate));
    const std::size_t irLength = start + decay;
    std::size_t longest = 0;
    for (const PointSource* s : sources) {
        longest = std::max(longest, s->signal.size());
    }
    // Linear convolution: no wrap-around into the samples used.
    const std::size_t n = nextPowerOfTwo(longest + irLength + 16);
    const ComplexFft& fft = ComplexFft::shared(n);
    Spectrum work(n);

    // One impulse response per microphone, each of unit energy, made diffuse by the factors.
    Gaussian gauss(seed);
    std::vector<std::vector<double>> ir(micCount, std::vector<double>(irLength, 0.0));
    for (auto& r : ir) {
        // 60 dB of amplitude decay over rt60: e^{-ln(1000) t / rt60}, one factor per sample.
        const double factor = std::exp(-6.907755278982137 / (acoustics.rt60S * rate));
        double envelope = 1.0;
        double energy = 0.0;
        for (std::size_t j = start; j < irLength; ++j) {
            r[j] = gauss.next() * envelope;
            energy += r[j] * r[j];
            envelope *= factor;
        }
        const double norm = energy > 0.0 ? 1.0 / (std::sqrt(energy) * acoustics.criticalDistanceM) : 0.0;
        for (double& v : r) {
            v *= norm;
        }
    }
    std::vector<Spectrum> independent(micCount);
    Spectrum spare;
    for (std::size_t m = 0; m < micCount; m += 2) {
        forwardPair(fft, ir[m], m + 1 < micCount ? &ir[m + 1] : nullptr, independent[m], spare, work);
        if (m + 1 < micCount) {
            independent[m + 1] = spare;
        }
    }
    const std::vector<Spectrum> response = mix(diffuseFactors(mics, acoustics.speedOfSoundMps, rateHz, n), independent);

    std::vector<Spectrum> sourceSpectra(sources.size());
    for (std::size_t s = 0; s < sources.size(); s += 2) {
        const bool pair = s + 1 < sources.size();
        forwardPair(fft, sources[s]->signal, pair ? &sources[s + 1]->signal : nullptr, sourceSpectra[s], spare, work);
        if (pair) {
            sourceSpectra[s + 1] = spare;
        }
    }
    Spectrum specA(n / 2 + 1);
    Spectrum specB(n / 2 + 1);
    for (std::size_t s = 0; s < sources.size(); ++s) {
        // Index of t = 0 in the convolution, less the direct delay.
        const long direct = std::lround(directDelaysS[s] * rate);
        const long origin = static_cast<long>(sources[s]->leadSamples) - direct;
        for (std::size_t m = 0; m < micCount; m += 2) {
            const bool pair = m + 1 < micCount;
            for (std::size_t k = 0; k <= n / 2; ++k) {
                specA[k] = mul(sourceSpectra[s][k], response[m][k]);
                specB[k] = pair ? mul(sourceSpectra[s][k], response[m + 1][k]) : Complex{};
            }
            inversePair(fft, specA, pair ? &specB : nullptr, work);
            for (std::size_t i = 0; i < samples; ++i) {
                const long j = origin + static_cast<long>(i);
                if (j < 0 || j >= static_cast<long>(n)) {
                    continue;
                }
                out[s][m][i] = work[static_cast<std::size_t>(j)].real();
                if (pair) {
                    out[s][m + 1][i] = work[static_cast<std::size_t>(j)].imag();
                }
            }
        }
    }
    return out;
}

Channels renderDiffuseNoise(double cornerHz, const std::vector<Vec2>& mics, double speedOfSoundMps, int rateHz,
                            std::size_t samples, std::uint64_t seed) {
    const std::size_t micCount = std::min(mics.size(), kMaxMics);
    Channels out = zeros(mics.size(), samples);
    if (micCount == 0 || samples == 0) {
        return out;
    }
    const std::size_t n = nextPowerOfTwo(samples);
    const ComplexFft& fft = ComplexFft::shared(n);
    Spectrum work(n);
    Rng rng(seed);
    // Independent spectra, shaped by sqrt of the power spectrum 1 / max(f, corner). Uniform
    // parts of unit variance rather than Gaussian ones (a third of the cost): the inverse FFT
    // sums thousands of bins into every sample, so the noise is Gaussian in time all the same.
    const double binHz = static_cast<double>(rateHz) / static_cast<double>(n);
    std::vector<Spectrum> independent(micCount, Spectrum(n / 2 + 1, Complex{}));
    for (std::size_t b = 1; b < n / 2; ++b) {
        const double amplitude = std::sqrt(3.0) / std::sqrt(std::max(binHz * static_cast<double>(b), cornerHz));
        for (std::size_t m = 0; m < micCount; ++m) {
            const double re = 2.0 * rng.uniform01() - 1.0;
            const double im = 2.0 * rng.uniform01() - 1.0;
            independent[m][b] = {amplitude * re, amplitude * im};
        }
    }
    const std::vector<Spectrum> field = mix(diffuseFactors(mics, speedOfSoundMps, rateHz, n), independent);
    for (std::size_t m = 0; m < micCount; m += 2) {
        const bool pair = m + 1 < micCount;
        inversePair(fft, field[m], pair ? &field[m + 1] : nullptr, work);
        for (std::size_t i = 0; i < samples; ++i) {
            out[m][i] = work[i].real();
            if (pair) {
                out[m + 1][i] = work[i].imag();
            }
        }
    }
    return out;
}

}  // namespace sim
