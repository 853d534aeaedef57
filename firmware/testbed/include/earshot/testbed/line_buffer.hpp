// SPDX-License-Identifier: MIT
#pragma once
// A fixed-size line builder with its own integer/float formatting, so the firmware never links
// printf (which drags in malloc through newlib's stdio buffers). Portable: the PIL host build
// formats its telemetry with the same code.
#include <array>
#include <cstdint>
#include <cstring>

namespace earshot::testbed {

class LineBuffer {
public:
    static constexpr std::size_t kCapacity = 320;

    LineBuffer& text(const char* s) {
        while (*s != '\0') {
            put(*s++);
        }
        return *this;
    }
    LineBuffer& u32(std::uint32_t value) {
        char digits[10];
        int n = 0;
        do {
            digits[n++] = static_cast<char>('0' + value % 10u);
            value /= 10u;
        } while (value != 0u && n < 10);
        while (n > 0) {
            put(digits[--n]);
        }
        return *this;
    }
    LineBuffer& i32(std::int32_t value) {
        if (value < 0) {
            put('-');
            return u32(0u - static_cast<std::uint32_t>(value));
        }
        return u32(static_cast<std::uint32_t>(value));
    }
    LineBuffer& hex32(std::uint32_t value) {
        for (int shift = 28; shift >= 0; shift -= 4) {
            put("0123456789abcdef"[(value >> shift) & 0xFu]);
        }
        return *this;
    }
    /// The float's IEEE bits as 8 hex digits: exact, for bit-for-bit comparison on the host.
    LineBuffer& bits(float value) {
        std::uint32_t raw = 0;
        std::memcpy(&raw, &value, sizeof raw);
        return hex32(raw);
    }
    /// Fixed-point decimal for humans (|value| < 2^31 / 10^decimals; else prints "ovf", NaN "nan").
    LineBuffer& fixed(float value, int decimals) {
        if (value != value) {
            return text("nan");
        }
        std::uint32_t scale = 1;
        for (int i = 0; i < decimals; ++i) {
            scale *= 10u;
        }
        const bool negative = value < 0.0f;
        const float magnitude = (negative ? -value : value) * static_cast<float>(scale) + 0.5f;
        if (!(magnitude < 2147483520.0f)) {
            return text("ovf");
        }
        const auto scaled = static_cast<std::uint32_t>(magnitude);
        if (negative) {
            put('-');
        }
        u32(scaled / scale);
        if (decimals > 0) {
            put('.');
            std::uint32_t frac = scaled % scale;
            for (std::uint32_t div = scale / 10u; div > 0u; div /= 10u) {
                put(static_cast<char>('0' + (frac / div) % 10u));
            }
        }
        return *this;
    }
    /// The line with a trailing newline, NUL-terminated (valid until the next change).
    [[nodiscard]] const char* terminated() {
        buffer_[length_] = '\n';
        buffer_[length_ + 1] = '\0';
        return buffer_.data();
    }
    void clear() { length_ = 0; }

private:
    void put(char c) {
        if (length_ < kCapacity) {
            buffer_[length_++] = c;
        }
    }
    std::array<char, kCapacity + 2> buffer_{};
    std::size_t length_ = 0;
};

}  // namespace earshot::testbed
