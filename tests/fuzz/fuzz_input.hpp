// SPDX-License-Identifier: MIT
#pragma once
// Reads fuzzer bytes as raw values: every float bit pattern (NaN, Inf, huge, subnormal) is
// reachable. Past the end of the data it yields zeros, so any input length is valid.
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace fuzz {

class Bytes {
public:
    Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

    template <class T>
    T take() {
        T value{};
        if (pos_ + sizeof(T) <= size_) {
            std::memcpy(&value, data_ + pos_, sizeof(T));
        }
        pos_ += sizeof(T);
        return value;
    }

private:
    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
};

/// Traps (a fuzzer finding) when a property does not hold.
inline void require(bool ok) {
    if (!ok) {
        __builtin_trap();
    }
}

}  // namespace fuzz
