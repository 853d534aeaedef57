// SPDX-License-Identifier: MIT
// The firmware consumer prints its one line through semihosting. No printf (it would link the
// heap): the figures are written as integers (ticks, millimetres).
#include <cstdint>

#include "../report.hpp"
#include "semihost.h"

namespace consumer {
namespace {

/// Appends `text` to buf at pos (bounded by kSize - 1).
constexpr int kSize = 160;
void append(char (&buf)[kSize], int& pos, const char* text) {
    while (*text != '\0' && pos < kSize - 1) {
        buf[pos++] = *text++;
    }
}

void appendInt(char (&buf)[kSize], int& pos, std::int32_t value) {
    char digits[12];
    int n = 0;
    std::uint32_t magnitude = value < 0 ? 0u - static_cast<std::uint32_t>(value) : static_cast<std::uint32_t>(value);
    do {
        digits[n++] = static_cast<char>('0' + magnitude % 10u);
        magnitude /= 10u;
    } while (magnitude != 0u);
    if (value < 0) {
        digits[n++] = '-';
    }
    while (n > 0 && pos < kSize - 1) {
        buf[pos++] = digits[--n];
    }
}

}  // namespace

void report(const Summary& s) {
    char line[kSize];
    int pos = 0;
    if (!s.ok) {
        append(line, pos, "earshot consumer FAILED: ");
        append(line, pos, s.failure);
    } else {
        append(line, pos, "earshot consumer ok: barrier row lgH2.u - rhs = ");
        appendInt(line, pos, static_cast<std::int32_t>(s.slackM * 1.0e6f));
        append(line, pos, "e-6 (nominal ");
        appendInt(line, pos, static_cast<std::int32_t>(s.nominalSlackM * 1.0e3f));
        append(line, pos, "e-3); loop reached the goal in ");
        appendInt(line, pos, static_cast<std::int32_t>(s.ticks));
        append(line, pos, " ticks, min clearance ");
        appendInt(line, pos, static_cast<std::int32_t>(s.minClearanceM * 1000.0f));
        append(line, pos, " mm");
    }
    line[pos++] = '\n';
    line[pos] = '\0';
    consumer_semihost_write0(line);
}

}  // namespace consumer
