// SPDX-License-Identifier: MIT
#pragma once
// Synthetic microphone-array signals for the bearing tests, all in double: a broadband source
// (white noise or a jackhammer-like train of decaying clicks), delayed per microphone by exact
// fractional delays applied in the frequency domain (a circular delay of the whole record, so
// every frame sees the same exact delay), plus independent white noise per microphone.
#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

#include "lcg.hpp"

namespace doa_test {

inline constexpr double kPi = 3.141592653589793;

/// In-place iterative radix-2 complex FFT in double (n a power of two), e^{-i} or e^{+i}.
inline void fftDouble(std::vector<std::complex<double>>& a, bool inverse) {
    const std::size_t n = a.size();
    for (std::size_t i = 1, j = 0; i < n; ++i) {
        std::size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) std::swap(a[i], a[j]);
    }
    std::vector<std::complex<double>> twiddle(n / 2);
    for (std::size_t k = 0; k < n / 2; ++k) {
        twiddle[k] = std::polar(1.0, (inverse ? 2.0 : -2.0) * kPi * static_cast<double>(k) / static_cast<double>(n));
    }
    for (std::size_t len = 2; len <= n; len <<= 1) {
        const std::size_t stride = n / len;
        for (std::size_t i = 0; i < n; i += len) {
            for (std::size_t k = 0; k < len / 2; ++k) {
                const std::complex<double> u = a[i + k];
                const std::complex<double> v = a[i + k + len / 2] * twiddle[k * stride];
                a[i + k] = u + v;
                a[i + k + len / 2] = u - v;
            }
        }
    }
    if (inverse) {
        for (auto& x : a) x /= static_cast<double>(n);
    }
}

enum class Source { WhiteNoise, Clicks };

/// n samples (a power of two) of the source at rateHz, unit-ish power.
inline std::vector<double> makeSource(Source kind, std::size_t n, double rateHz, support::Lcg& rng) {
    std::vector<double> s(n, 0.0);
    if (kind == Source::WhiteNoise) {
        for (auto& v : s) v = rng.normal();
        return s;
    }
    // Jackhammer-like: blows at 15-33 Hz with 5 % period jitter, each a broadband click (decay
    // 0.7-1.5 ms) and three ringing partials at 1.5-5 kHz (decay 4-15 ms).
    const double rate = 15.0 + 18.0 * rng.uniform();
    double t = 0.01 * rng.uniform();
    while (t < static_cast<double>(n) / rateHz) {
        const std::size_t start = static_cast<std::size_t>(t * rateHz);
        const double clickDecay = (0.7e-3 + 0.8e-3 * rng.uniform()) * rateHz;
        double freq[3], decay[3], amp[3], phase[3];
        for (int k = 0; k < 3; ++k) {
            freq[k] = 1500.0 + 3500.0 * rng.uniform();
            decay[k] = (4e-3 + 11e-3 * rng.uniform()) * rateHz;
            amp[k] = 0.2 + 0.3 * rng.uniform();
            phase[k] = 2.0 * kPi * rng.uniform();
        }
        const std::size_t len = static_cast<std::size_t>(0.03 * rateHz);
        for (std::size_t i = 0; i < len && start + i < n; ++i) {
            const double di = static_cast<double>(i);
            double v = rng.normal() * std::exp(-di / clickDecay);
            for (int k = 0; k < 3; ++k) {
                v += amp[k] * std::exp(-di / decay[k]) * std::sin(2.0 * kPi * freq[k] * di / rateHz + phase[k]);
            }
            s[start + i] += v;
        }
        t += (1.0 + 0.05 * (2.0 * rng.uniform() - 1.0)) / rate;
    }
    return s;
}

inline double power(const std::vector<double>& x) {
    double p = 0.0;
    for (double v : x) p += v * v;
    return p / static_cast<double>(x.size());
}

/// Copies of s delayed by delays[m] samples (fractional, circular, exact: e^{-i w d} per bin;
/// the Nyquist bin, whose phase a real signal cannot carry, is dropped).
inline std::vector<std::vector<double>> delayed(const std::vector<double>& s, const std::vector<double>& delays) {
    const std::size_t n = s.size();
    std::vector<std::complex<double>> spec(s.begin(), s.end());
    fftDouble(spec, false);
    std::vector<std::vector<double>> out;
    for (double d : delays) {
        std::vector<std::complex<double>> y(n);
        for (std::size_t k = 1; k < n / 2; ++k) {
            const double w = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
            y[k] = spec[k] * std::polar(1.0, -w * d);
            y[n - k] = std::conj(y[k]);
        }
        y[0] = spec[0];
        fftDouble(y, true);
        std::vector<double> r(n);
        for (std::size_t i = 0; i < n; ++i) r[i] = y[i].real();
        out.push_back(std::move(r));
    }
    return out;
}

struct Mic {
    double x;
    double y;
};

/// Far-field arrival delays [samples] of a plane wave from azimuth thetaRad: -(p . u) / c * fs.
inline std::vector<double> planeWaveDelays(const std::vector<Mic>& mics, double thetaRad, double rateHz,
                                           double speedMps = 343.0) {
    std::vector<double> d;
    for (const Mic& m : mics) {
        d.push_back(-(m.x * std::cos(thetaRad) + m.y * std::sin(thetaRad)) / speedMps * rateHz);
    }
    return d;
}

/// Interleaved float frames: channels[m] scaled to an RMS of `level`, plus independent white
/// noise per channel at snrDb below the signal (no noise for snrDb >= 200).
inline std::vector<float> interleave(const std::vector<std::vector<double>>& channels, double snrDb, double level,
                                     support::Lcg& rng) {
    const std::size_t m = channels.size();
    const std::size_t n = channels[0].size();
    const double p = power(channels[0]);
    const double gain = level / std::sqrt(p);
    const double noise = snrDb >= 200.0 ? 0.0 : level / std::sqrt(std::pow(10.0, snrDb / 10.0));
    std::vector<float> out(m * n);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c < m; ++c) {
            out[i * m + c] = static_cast<float>(gain * channels[c][i] + noise * rng.normal());
        }
    }
    return out;
}

/// Smallest absolute difference between two angles [rad].
inline double angleError(double a, double b) {
    double d = std::fmod(a - b, 2.0 * kPi);
    if (d > kPi) d -= 2.0 * kPi;
    if (d < -kPi) d += 2.0 * kPi;
    return std::fabs(d);
}

}  // namespace doa_test
