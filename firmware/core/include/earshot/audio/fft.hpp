// SPDX-License-Identifier: MIT
#pragma once
// Real-input FFT of a power-of-two size up to 1024, in place, no heap.

namespace earshot::audio {

inline constexpr int kMinFftSize = 8;
inline constexpr int kMaxFftSize = 1024;

/// Real FFT of N = size() points through an N/2-point complex FFT (iterative radix-2 with
/// stages merged in pairs, one pass per two stages) and a split step. Twiddles come from the
/// compile-time table in unit_circle.hpp (sizes below 1024 stride through it), so the object
/// holds only its size. Bounded loops, no recursion.
///
/// Packed spectrum (N floats): [0] = X_0 and [1] = X_{N/2} (both real), then Re X_k, Im X_k
/// at [2k], [2k + 1] for 1 <= k < N/2. X_k = sum_n x_n e^{-2 pi i k n / N}.
class RealFft {
public:
    /// 1024 points.
    RealFft() = default;
    /// size if it is a power of two in [8, 1024], else 1024 (see setSize).
    explicit RealFft(int size) { (void)setSize(size); }

    /// Sets N. Returns false and leaves the size unchanged unless size is a power of two in
    /// [kMinFftSize, kMaxFftSize].
    [[nodiscard]] bool setSize(int size);
    [[nodiscard]] int size() const { return size_; }

    /// N real samples in, their packed spectrum out (unscaled).
    void forward(float* data) const;
    /// A packed spectrum in, x_n = (1/N) sum_k X_k e^{+2 pi i k n / N} out: forward's inverse.
    void inverse(float* data) const;

private:
    int size_ = kMaxFftSize;
    int stride_ = 1;  // table steps per 1/N of a turn
};

}  // namespace earshot::audio
