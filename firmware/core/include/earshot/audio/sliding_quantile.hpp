// SPDX-License-Identifier: MIT
#pragma once
// Rolling median and quantiles of a stream. Fixed capacity, no heap, bounded cost per push.
#include <algorithm>
#include <array>
#include <cstddef>

#include "earshot/container/ring.hpp"

namespace earshot::audio {

/// Sliding window of the last `window` values kept sorted, for an exact rolling median or any
/// quantile. Push is O(log n) search plus one bounded memmove of at most Capacity floats.
template <int Capacity>
class SlidingQuantile {
    static_assert(Capacity >= 1);

public:
    /// window is clamped to [1, Capacity].
    explicit SlidingQuantile(int window = Capacity) { setWindow(window); }

    void setWindow(int window) { ring_.setWindow(window); }
    void clear() { ring_.clear(); }
    [[nodiscard]] int size() const { return ring_.size(); }
    [[nodiscard]] int window() const { return ring_.window(); }
    [[nodiscard]] bool full() const { return ring_.full(); }

    /// Adds a value; the oldest one leaves once the window is full. Values must be finite.
    /// When full, the sorted view is updated with one shift between the old and the new value's
    /// positions (short for slowly varying data such as frame levels).
    void push(float value) {
        if (ring_.full()) {
            replaceSorted(ring_[0], value);
        } else {
            insertSorted(value);
        }
        ring_.push(value);
    }

    /// Median of the window (mean of the two middle values for an even count); 0 when empty.
    [[nodiscard]] float median() const {
        const int count = ring_.size();
        if (count == 0) {
            return 0.0f;
        }
        const int mid = count / 2;
        if ((count & 1) != 0) {
            return sorted_[static_cast<std::size_t>(mid)];
        }
        return 0.5f * (sorted_[static_cast<std::size_t>(mid - 1)] + sorted_[static_cast<std::size_t>(mid)]);
    }

    /// Lower empirical quantile: the value of rank floor(q * (n - 1)) (q in [0, 1]); 0 when empty.
    [[nodiscard]] float quantile(float q) const {
        const int count = ring_.size();
        if (count == 0) {
            return 0.0f;
        }
        const float qc = q < 0.0f ? 0.0f : (q > 1.0f ? 1.0f : q);
        const int rank = static_cast<int>(qc * static_cast<float>(count - 1));
        return sorted_[static_cast<std::size_t>(rank)];
    }

private:
    // First index whose value is >= v (sorted_ is ascending over [0, n)).
    [[nodiscard]] int lowerBound(float v, int n) const {
        int lo = 0;
        int hi = n;
        while (lo < hi) {
            const int mid = (lo + hi) / 2;
            if (sorted_[static_cast<std::size_t>(mid)] < v) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        return lo;
    }
    void replaceSorted(float oldValue, float newValue) {
        const int n = ring_.size();
        int posOld = lowerBound(oldValue, n);
        posOld = posOld >= n ? n - 1 : posOld;  // cannot happen for finite values; stays in bounds regardless
        const int posNew = lowerBound(newValue, n);
        float* v = sorted_.data();
        // Shift only the values between the two positions by one (a memmove), then drop the new
        // value into the gap.
        if (posNew > posOld) {
            std::copy(v + posOld + 1, v + posNew, v + posOld);
            v[posNew - 1] = newValue;
        } else {
            std::copy_backward(v + posNew, v + posOld, v + posOld + 1);
            v[posNew] = newValue;
        }
    }
    // Before the ring takes the value: the sorted view holds ring_.size() values.
    void insertSorted(float value) {
        const int n = ring_.size();
        const int pos = lowerBound(value, n);
        float* v = sorted_.data();
        std::copy_backward(v + pos, v + n, v + n + 1);
        v[pos] = value;
    }

    Ring<float, Capacity> ring_;
    std::array<float, Capacity> sorted_{};  // the ring's values, ascending
};

}  // namespace earshot::audio
