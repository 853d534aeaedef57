// SPDX-License-Identifier: MIT
#include "sim/fractional_delay.hpp"

#include <algorithm>
#include <cmath>

namespace sim {

namespace {

constexpr double kBeta = 8.0;

double besselI0(double x) {
    double term = 1.0;
    double sum = 1.0;
    for (int k = 1; k < 60; ++k) {
        const double q = x / (2.0 * k);
        term *= q * q;
        sum += term;
    }
    return sum;
}

}  // namespace

FractionalDelay::FractionalDelay() {
    const int entries = 2 * kHalfTaps * kPhases + 1;
    table_.resize(static_cast<std::size_t>(entries) + 1, 0.0);  // one spare for the interpolation
    const double norm = besselI0(kBeta);
    for (int j = 0; j < entries; ++j) {
        const double x = -kHalfTaps + static_cast<double>(j) / kPhases;
        const double u = x / kHalfTaps;
        const double window = u * u < 1.0 ? besselI0(kBeta * std::sqrt(1.0 - u * u)) / norm : 0.0;
        const double sinc = x == 0.0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
        table_[static_cast<std::size_t>(j)] = sinc * window;
    }
}

double FractionalDelay::kernel(double offset) const {
    const double p = (offset + kHalfTaps) * kPhases;
    if (!(p >= 0.0 && p < 2.0 * kHalfTaps * kPhases)) {
        return 0.0;
    }
    const auto j = static_cast<std::size_t>(p);
    const double a = p - static_cast<double>(j);
    return table_[j] + a * (table_[j + 1] - table_[j]);
}

const FractionalDelay& FractionalDelay::instance() {
    static const FractionalDelay kernel;
    return kernel;
}

void FractionalDelay::place(double position, Taps& taps) const {
    const double base = std::floor(position);
    const double fraction = position - base;
    taps.first = static_cast<long>(base) - kHalfTaps + 1;
    if (fraction == taps.fraction) {
        return;
    }
    taps.fraction = fraction;
    // Tap t at offset position - (first + t) = kHalfTaps - 1 - t + fraction: table index
    // p - t kPhases, the same fraction a of a table step for every tap.
    const double p = (fraction + 2 * kHalfTaps - 1) * kPhases;
    const auto j0 = static_cast<long>(p);
    const double a = p - static_cast<double>(j0);
    for (long t = 0; t < 2 * kHalfTaps; ++t) {
        const double* h = table_.data() + (j0 - t * kPhases);
        taps.weight[static_cast<std::size_t>(t)] = h[0] + a * (h[1] - h[0]);
    }
}

double FractionalDelay::apply(const double* x, std::size_t size, const Taps& taps) {
    const long first = taps.first;
    const long begin = first < 0 ? -first : 0;
    const long end = std::min<long>(2 * kHalfTaps, static_cast<long>(size) - first);
    const double* w = taps.weight.data();
    double sum = 0.0;
    for (long t = begin; t < end; ++t) {
        sum += x[first + t] * w[t];
    }
    return sum;
}

double FractionalDelay::at(const double* x, std::size_t size, double position) const {
    Taps taps;
    place(position, taps);
    return apply(x, size, taps);
}

}  // namespace sim
