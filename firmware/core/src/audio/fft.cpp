// SPDX-License-Identifier: MIT
// Real FFT through a half-size complex FFT: bit reversal, radix-2 stages merged in pairs (one
// load and store of the data per two stages), and the split step between the two.
#include "earshot/audio/fft.hpp"

#include <cstddef>

#include "earshot/audio/unit_circle.hpp"

namespace earshot::audio {

namespace {

struct Complex {
    float re;
    float im;
};

// Always inlined: at -Os the compiler would call these from the butterfly loops.
[[gnu::always_inline]] inline Complex operator+(Complex a, Complex b) { return {a.re + b.re, a.im + b.im}; }
[[gnu::always_inline]] inline Complex operator-(Complex a, Complex b) { return {a.re - b.re, a.im - b.im}; }
[[gnu::always_inline]] inline Complex operator*(Complex a, Complex b) {
    return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}

[[gnu::always_inline]] inline Complex load(const float* z, int i) {
    const std::ptrdiff_t k = 2 * static_cast<std::ptrdiff_t>(i);
    return {z[k], z[k + 1]};
}
[[gnu::always_inline]] inline void store(float* z, int i, Complex v) {
    const std::ptrdiff_t k = 2 * static_cast<std::ptrdiff_t>(i);
    z[k] = v.re;
    z[k + 1] = v.im;
}

/// e^{-2 pi i k / 1024} (forward) or its conjugate (inverse), 0 <= k < 512.
template <bool Inverse>
[[gnu::always_inline]] inline Complex twiddle(int k) {
    const std::size_t i = 2 * static_cast<std::size_t>(k);
    const float c = kHalfTurn[i];
    const float s = kHalfTurn[i + 1];
    return {c, Inverse ? s : -s};
}

/// Gold-Rader bit reversal of m complex values; the inner loop runs at most log2(m) times.
void bitReverse(float* z, int m) {
    int j = 0;
    for (int i = 0; i < m - 1; ++i) {
        if (i < j) {
            const Complex t = load(z, i);
            store(z, i, load(z, j));
            store(z, j, t);
        }
        int bit = m >> 1;
        while ((j & bit) != 0) {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
    }
}

/// One radix-2^2 butterfly over a0..a3 = z[b], z[b+h], z[b+2h], z[b+3h]: span h with w1 =
/// W_{2h}^j on (a0, a1) and (a2, a3), then span 2h with w2 = W_{4h}^j on (b0, b2) and
/// W_{4h}^{j+h} = w2 * (-+i) on (b1, b3). Trivial: j = 0, both twiddles 1 (no multiplies).
template <bool Inverse, bool Trivial>
[[gnu::always_inline]] inline void butterfly4(float* z, int b, int h, Complex w1, Complex w2) {
    const Complex a0 = load(z, b);
    const Complex a1 = load(z, b + h);
    const Complex a2 = load(z, b + 2 * h);
    const Complex a3 = load(z, b + 3 * h);
    const Complex t = Trivial ? a1 : w1 * a1;
    const Complex u = Trivial ? a3 : w1 * a3;
    const Complex b0 = a0 + t;
    const Complex b1 = a0 - t;
    const Complex b2 = a2 + u;
    const Complex b3 = a2 - u;
    const Complex v = Trivial ? b2 : w2 * b2;
    const Complex q = Trivial ? b3 : w2 * b3;
    const Complex qr = Inverse ? Complex{-q.im, q.re} : Complex{q.im, -q.re};
    store(z, b, b0 + v);
    store(z, b + 2 * h, b0 - v);
    store(z, b + h, b1 + qr);
    store(z, b + 3 * h, b1 - qr);
}

/// In-place complex DIT FFT of m = 2^s values (4 <= m <= 512), unscaled, e^{-i} (forward) or
/// e^{+i} (inverse). After the bit reversal an odd s takes one twiddle-free span-1 stage; the
/// remaining stages go two at a time: spans h and 2h over blocks of 4h values.
template <bool Inverse>
void complexFft(float* z, int m, int log2m) {
    bitReverse(z, m);
    int h = 1;
    if ((log2m & 1) != 0) {
        for (int b = 0; b < m; b += 2) {
            const Complex a = load(z, b);
            const Complex c = load(z, b + 1);
            store(z, b, a + c);
            store(z, b + 1, a - c);
        }
        h = 2;
    }
    const Complex one{1.0f, 0.0f};
    for (; h < m; h *= 4) {
        const int quad = 4 * h;
        const int step1 = kTurnSteps / (2 * h);  // W_{2h}^j = e^{-2 pi i j step1 / 1024}
        const int step2 = kTurnSteps / (4 * h);  // W_{4h}^j
        for (int b = 0; b < m; b += quad) {
            butterfly4<Inverse, true>(z, b, h, one, one);
        }
        for (int j = 1; j < h; ++j) {
            const Complex w1 = twiddle<Inverse>(j * step1);
            const Complex w2 = twiddle<Inverse>(j * step2);
            for (int b = j; b < m; b += quad) {
                butterfly4<Inverse, false>(z, b, h, w1, w2);
            }
        }
    }
}

int log2Of(int n) {
    int s = 0;
    while ((1 << s) < n && s < 30) {
        ++s;
    }
    return s;
}

}  // namespace

bool RealFft::setSize(int size) {
    if (size < kMinFftSize || size > kMaxFftSize || (size & (size - 1)) != 0) {
        return false;
    }
    size_ = size;
    stride_ = kTurnSteps / size;
    return true;
}

// z_m = x_{2m} + i x_{2m+1} is already the layout of the real input. With Z its M-point FFT
// (M = N/2): X_k = E_k + W^k O_k and X_{M-k} = conj(E_k - W^k O_k), where
// E_k = (Z_k + conj Z_{M-k}) / 2, O_k = (Z_k - conj Z_{M-k}) / 2i and W = e^{-2 pi i / N}.
void RealFft::forward(float* data) const {
    const int m = size_ / 2;
    complexFft<false>(data, m, log2Of(m));
    const float z0r = data[0];
    const float z0i = data[1];
    data[0] = z0r + z0i;  // X_0
    data[1] = z0r - z0i;  // X_{N/2}
    for (int k = 1; k < m / 2; ++k) {
        const Complex zk = load(data, k);
        const Complex zm = load(data, m - k);
        const Complex e{0.5f * (zk.re + zm.re), 0.5f * (zk.im - zm.im)};
        const Complex o{0.5f * (zk.im + zm.im), -0.5f * (zk.re - zm.re)};
        const Complex wo = twiddle<false>(k * stride_) * o;
        store(data, k, e + wo);
        const Complex d = e - wo;
        store(data, m - k, Complex{d.re, -d.im});
    }
    data[m + 1] = -data[m + 1];  // X_{N/4} = conj Z_{M/2}
}

// The split step undone (E_k, O_k from X_k and X_{M-k}, Z_k = E_k + i O_k), with the 1/M of the
// inverse complex FFT folded in, then the inverse complex FFT leaves x in place.
void RealFft::inverse(float* data) const {
    const int m = size_ / 2;
    const float g = 1.0f / static_cast<float>(size_);
    const float x0 = data[0];
    const float xm = data[1];
    data[0] = (x0 + xm) * g;
    data[1] = (x0 - xm) * g;
    for (int k = 1; k < m / 2; ++k) {
        const Complex xk = load(data, k);
        const Complex xj = load(data, m - k);
        const Complex e{(xk.re + xj.re) * g, (xk.im - xj.im) * g};
        const Complex d{(xk.re - xj.re) * g, (xk.im + xj.im) * g};
        const Complex o = twiddle<true>(k * stride_) * d;
        store(data, k, Complex{e.re - o.im, e.im + o.re});      // E + i O
        store(data, m - k, Complex{e.re + o.im, o.re - e.im});  // conj E + i conj O
    }
    data[m] = 2.0f * g * data[m];
    data[m + 1] = -2.0f * g * data[m + 1];
    complexFft<true>(data, m, log2Of(m));
}

}  // namespace earshot::audio
