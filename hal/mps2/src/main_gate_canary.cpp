// SPDX-License-Identifier: MIT
// Deliberately violates every gate so the gate tests are shown to catch what they should:
// heap and abort symbols (malloc, operator new/delete), 100 KiB of constants in flash, 40 KiB of
// .bss and a 5 KiB stack frame. Never run; only inspected by the gates.
#include <cstdint>
#include <cstdlib>
#include <new>

extern "C" {
__attribute__((used)) std::uint8_t earshotCanaryBss[40 * 1024];
__attribute__((used)) const std::uint32_t earshotCanaryTable[100 * 1024 / 4] = {1u, 2u, 3u};
}

namespace {
volatile std::uint32_t gIndex = 5;

__attribute__((noinline)) std::uint32_t deepFrame(std::uint32_t seed) {
    volatile std::uint8_t frame[5 * 1024];
    for (std::uint32_t i = 0; i < sizeof frame; ++i) {
        frame[i] = static_cast<std::uint8_t>(seed + i);
    }
    return frame[seed % sizeof frame];
}
}  // namespace

int main() {
    void* p = std::malloc(16);
    int* q = new int(3);
    earshotCanaryBss[gIndex] = static_cast<std::uint8_t>(*q);
    const std::uint32_t r = deepFrame(earshotCanaryBss[gIndex]) + earshotCanaryTable[gIndex];
    delete q;
    std::free(p);
    if (r == 0u) {
        std::abort();
    }
    return static_cast<int>(r);
}
