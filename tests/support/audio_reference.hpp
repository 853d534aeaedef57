// SPDX-License-Identifier: MIT
#pragma once
// Double-precision references of the audio features, written directly from their definitions.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace reference {

/// Median of the values (the mean of the middle two for an even count).
inline double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return (n % 2 == 1) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// rho(tau) over a window exactly as the paper writes it; 0 for a flat window.
inline double rhoDirect(const std::vector<double>& w, int tau) {
    const int n = static_cast<int>(w.size());
    double mean = 0.0;
    for (double x : w) {
        mean += x;
    }
    mean /= n;
    double num = 0.0;
    double den = 0.0;
    for (int t = 0; t < n; ++t) {
        den += (w[static_cast<std::size_t>(t)] - mean) * (w[static_cast<std::size_t>(t)] - mean);
        if (t + tau < n) {
            num += (w[static_cast<std::size_t>(t)] - mean) * (w[static_cast<std::size_t>(t + tau)] - mean);
        }
    }
    return den > 0.0 ? num / den : 0.0;
}

}  // namespace reference
