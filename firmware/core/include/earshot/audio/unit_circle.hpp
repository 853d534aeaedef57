// SPDX-License-Identifier: MIT
#pragma once
// Cosine and sine of 2 pi k / 1024 as a compile-time table (in flash), shared by the FFT's
// twiddles, the analysis window and the steering grid. Computed in double by constexpr series,
// so host and MCU hold the same bits whatever their C library's sinf.
#include <array>

namespace earshot::audio {

/// Steps of the table per full turn.
inline constexpr int kTurnSteps = 1024;

namespace detail {

inline constexpr double kPiDouble = 3.14159265358979323846;

/// sin(x) in double for any finite x at compile time: reduced to [-pi/2, pi/2], then Taylor
/// to x^27 (error below 1e-17 there).
constexpr double sinDouble(double x) {
    const double twoPi = 2.0 * kPiDouble;
    const double turns = x / twoPi;
    const long long whole = static_cast<long long>(turns < 0.0 ? turns - 0.5 : turns + 0.5);
    x -= static_cast<double>(whole) * twoPi;  // [-pi, pi]
    if (x > 0.5 * kPiDouble) {
        x = kPiDouble - x;
    } else if (x < -0.5 * kPiDouble) {
        x = -kPiDouble - x;
    }
    double term = x;
    double sum = x;
    for (int n = 1; n <= 13; ++n) {
        term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
        sum += term;
    }
    return sum;
}

constexpr double cosDouble(double x) { return sinDouble(x + 0.5 * kPiDouble); }

/// {cos, sin} of 2 pi k / 1024 interleaved, k in [0, 512).
constexpr std::array<float, kTurnSteps> makeHalfTurn() {
    std::array<float, kTurnSteps> t{};
    for (int k = 0; k < kTurnSteps / 2; ++k) {
        const double a = 2.0 * kPiDouble * static_cast<double>(k) / static_cast<double>(kTurnSteps);
        const std::size_t i = 2 * static_cast<std::size_t>(k);
        t[i] = static_cast<float>(cosDouble(a));
        t[i + 1] = static_cast<float>(sinDouble(a));
    }
    return t;
}

}  // namespace detail

/// cos(2 pi k / 1024) at [2k] and sin(2 pi k / 1024) at [2k + 1], for k in [0, 512): half a turn.
inline constexpr std::array<float, kTurnSteps> kHalfTurn = detail::makeHalfTurn();

/// cos(2 pi k / 1024) for any integer k (the table and its half-turn symmetry).
[[nodiscard, gnu::always_inline]] constexpr float cosTurn(int k) {
    const int r = k & (kTurnSteps - 1);
    const int h = r & (kTurnSteps / 2 - 1);
    const float c = kHalfTurn[2 * static_cast<std::size_t>(h)];
    return r < kTurnSteps / 2 ? c : -c;
}

/// sin(2 pi k / 1024) for any integer k.
[[nodiscard, gnu::always_inline]] constexpr float sinTurn(int k) {
    const int r = k & (kTurnSteps - 1);
    const int h = r & (kTurnSteps / 2 - 1);
    const float s = kHalfTurn[2 * static_cast<std::size_t>(h) + 1];
    return r < kTurnSteps / 2 ? s : -s;
}

}  // namespace earshot::audio
