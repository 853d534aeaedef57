// SPDX-License-Identifier: MIT
// Iterative radix-2 decimation in time over interleaved doubles: bit reversal from a table,
// then log2(N) stages, each reading its own contiguous twiddles.
#include "sim/complex_fft.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

namespace sim {

ComplexFft::ComplexFft(std::size_t size) : size_(2) {
    while (size_ < size) {
        size_ *= 2;
    }
    const std::size_t n = size_;
    // Stage of span len starts at entry len/2 - 1 (1 + 2 + ... + len/4 entries before it).
    twiddles_.resize(2 * (n - 1));
    for (std::size_t len = 2; len <= n; len *= 2) {
        double* w = twiddles_.data() + 2 * (len / 2 - 1);
        for (std::size_t k = 0; k < len / 2; ++k) {
            // From the angle each time (not a recurrence), so the error does not grow with k.
            const double a = -2.0 * M_PI * static_cast<double>(k) / static_cast<double>(len);
            w[2 * k] = std::cos(a);
            w[2 * k + 1] = std::sin(a);
        }
    }
    for (std::size_t i = 1, j = 0; i < n; ++i) {
        std::size_t bit = n >> 1;
        for (; (j & bit) != 0; bit >>= 1) {
            j ^= bit;
        }
        j ^= bit;
        if (i < j) {
            swaps_.push_back(static_cast<std::uint32_t>(i));
            swaps_.push_back(static_cast<std::uint32_t>(j));
        }
    }
}

const ComplexFft& ComplexFft::shared(std::size_t size) {
    static std::mutex mutex;
    static std::map<std::size_t, std::unique_ptr<ComplexFft>> cache;
    std::size_t n = 2;
    while (n < size) {
        n *= 2;
    }
    const std::lock_guard<std::mutex> lock(mutex);
    std::unique_ptr<ComplexFft>& slot = cache[n];
    if (!slot) {
        slot = std::make_unique<ComplexFft>(n);
    }
    return *slot;
}

// std::complex<double> is layout-compatible with double[2] (the standard guarantees it).
void ComplexFft::forward(std::vector<std::complex<double>>& data) const {
    transform(reinterpret_cast<double*>(data.data()), false);
}

void ComplexFft::inverse(std::vector<std::complex<double>>& data) const {
    double* z = reinterpret_cast<double*>(data.data());
    transform(z, true);
    const double scale = 1.0 / static_cast<double>(size_);
    for (std::size_t i = 0; i < 2 * size_; ++i) {
        z[i] *= scale;
    }
}

void ComplexFft::transform(double* z, bool inverse) const {
    const std::size_t n = size_;
    for (std::size_t s = 0; s < swaps_.size(); s += 2) {
        const std::size_t i = 2 * swaps_[s];
        const std::size_t j = 2 * swaps_[s + 1];
        std::swap(z[i], z[j]);
        std::swap(z[i + 1], z[j + 1]);
    }
    const double sign = inverse ? -1.0 : 1.0;  // the inverse uses the conjugate twiddles
    for (std::size_t len = 2; len <= n; len *= 2) {
        const std::size_t half = len / 2;
        const double* w = twiddles_.data() + 2 * (half - 1);
        for (std::size_t i = 0; i < n; i += len) {
            double* a = z + 2 * i;
            double* b = a + 2 * half;
            for (std::size_t k = 0; k < half; ++k) {
                const double wr = w[2 * k];
                const double wi = sign * w[2 * k + 1];
                const double br = b[2 * k];
                const double bi = b[2 * k + 1];
                const double vr = br * wr - bi * wi;
                const double vi = br * wi + bi * wr;
                b[2 * k] = a[2 * k] - vr;
                b[2 * k + 1] = a[2 * k + 1] - vi;
                a[2 * k] += vr;
                a[2 * k + 1] += vi;
            }
        }
    }
}

}  // namespace sim
