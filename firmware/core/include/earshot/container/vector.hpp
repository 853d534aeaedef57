// SPDX-License-Identifier: MIT
#pragma once
// A fixed-capacity vector: std::array storage plus a size, never allocates. Every element is
// always a constructed value (the array is value-initialised once), so growing the size with
// resize() exposes the previous contents: callers that grow it overwrite what they use.
#include <array>
#include <cstddef>

namespace earshot {

template <class T, int N>
class Vector {
    static_assert(N > 0, "capacity must be positive");

public:
    /// Appends `value`. False (and no change) when full.
    bool push(const T& value) {
        if (size_ >= N) {
            return false;
        }
        items_[static_cast<std::size_t>(size_++)] = value;
        return true;
    }
    /// Sets the size, clamped to [0, N]; elements keep their values.
    void resize(int size) { size_ = size < 0 ? 0 : (size > N ? N : size); }
    void clear() { size_ = 0; }

    [[nodiscard]] int size() const { return size_; }
    [[nodiscard]] bool empty() const { return size_ == 0; }
    [[nodiscard]] bool full() const { return size_ == N; }
    [[nodiscard]] static constexpr int capacity() { return N; }

    /// Unchecked access, i in [0, capacity()).
    [[nodiscard]] T& operator[](int i) { return items_[static_cast<std::size_t>(i)]; }
    [[nodiscard]] const T& operator[](int i) const { return items_[static_cast<std::size_t>(i)]; }

    [[nodiscard]] T* data() { return items_.data(); }
    [[nodiscard]] const T* data() const { return items_.data(); }
    [[nodiscard]] T* begin() { return items_.data(); }
    [[nodiscard]] T* end() { return items_.data() + size_; }
    [[nodiscard]] const T* begin() const { return items_.data(); }
    [[nodiscard]] const T* end() const { return items_.data() + size_; }

private:
    std::array<T, static_cast<std::size_t>(N)> items_{};
    int size_ = 0;
};

}  // namespace earshot
