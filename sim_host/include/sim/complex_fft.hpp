// SPDX-License-Identifier: MIT
#pragma once
// Complex FFT in double for the host renderers: a power-of-two size, twiddles and bit-reversal
// table computed once per size and shared (ComplexFft::shared), so a trial's many transforms
// cost only the butterflies.
#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sim {

class ComplexFft {
public:
    /// size: a power of two >= 2 (anything else is rounded up to one).
    explicit ComplexFft(std::size_t size);
    /// One instance per size for the whole process (thread-safe; never freed).
    [[nodiscard]] static const ComplexFft& shared(std::size_t size);

    [[nodiscard]] std::size_t size() const { return size_; }
    /// In place, unscaled: X_k = sum_n x_n e^{-2 pi i k n / N}. data.size() must equal size().
    void forward(std::vector<std::complex<double>>& data) const;
    /// In place: x_n = (1/N) sum_k X_k e^{+2 pi i k n / N}, forward's inverse.
    void inverse(std::vector<std::complex<double>>& data) const;

private:
    void transform(double* z, bool inverse) const;

    std::size_t size_;
    std::vector<double> twiddles_;      // per stage of span len: e^{-2 pi i k / len}, k < len/2 (re, im)
    std::vector<std::uint32_t> swaps_;  // bit-reversal pairs (i, j), i < j
};

}  // namespace sim
