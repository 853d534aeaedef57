// SPDX-License-Identifier: MIT
#pragma once
// Fixed-capacity ring buffer: no heap, bounded, constant cost per push.
#include <array>
#include <cstddef>

namespace earshot {

/// The last window() values pushed (window() <= N, set at run time), oldest first.
/// push() overwrites the oldest value once the ring is full. Indices are int, as in the code
/// that uses it; every access is in bounds for indices in [0, size()).
template <class T, int N>
class Ring {
    static_assert(N >= 1);

public:
    Ring() = default;
    /// window is clamped to [1, N].
    explicit Ring(int window) { setWindow(window); }

    /// Sets the window (clamped to [1, N]) and empties the ring.
    void setWindow(int window) {
        window_ = window < 1 ? 1 : (window > N ? N : window);
        clear();
    }
    void clear() {
        count_ = 0;
        head_ = 0;
    }
    [[nodiscard]] static constexpr int capacity() { return N; }
    [[nodiscard]] int window() const { return window_; }
    [[nodiscard]] int size() const { return count_; }
    [[nodiscard]] bool empty() const { return count_ == 0; }
    [[nodiscard]] bool full() const { return count_ == window_; }

    /// Appends a value; once full, the oldest one is overwritten.
    void push(const T& value) {
        buf_[static_cast<std::size_t>(head_)] = value;
        head_ = head_ + 1 == window_ ? 0 : head_ + 1;
        if (count_ < window_) {
            ++count_;
        }
    }

    /// Value i of the window, 0 = oldest (0 <= i < size()).
    [[nodiscard]] const T& operator[](int i) const {
        int idx = head_ - count_ + i;
        if (idx < 0) {
            idx += window_;
        }
        return buf_[static_cast<std::size_t>(idx)];
    }
    /// Value k from the newest, 0 = newest (0 <= k < size()).
    [[nodiscard]] const T& fromNewest(int k) const {
        int idx = head_ - 1 - k;
        if (idx < 0) {
            idx += window_;
        }
        return buf_[static_cast<std::size_t>(idx)];
    }
    /// Value in storage slot i (0 <= i < size()). The slots hold the window's values: oldest
    /// first until the first overwrite, rotated after it. For reductions over the whole window whose
    /// floating-point order must not follow the ring's rotation.
    [[nodiscard]] const T& slot(int i) const { return buf_[static_cast<std::size_t>(i)]; }

private:
    std::array<T, N> buf_{};
    int window_ = N;
    int count_ = 0;
    int head_ = 0;  // next write position (the oldest value once full)
};

}  // namespace earshot
