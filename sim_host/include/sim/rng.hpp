// SPDX-License-Identifier: MIT
#pragma once
// Portable deterministic random numbers: SplitMix64 and a bit-exact uniform double (no
// std::uniform_real_distribution, whose output is implementation-defined).
#include <cstdint>

namespace sim {

[[nodiscard]] inline std::uint64_t splitMix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// The seed of trial `trial` in a study seeded with `seed`: depends on nothing else, so a trial
/// gives the same result in a serial run, a parallel run and any shard.
[[nodiscard]] inline std::uint64_t trialSeed(std::uint64_t seed, std::uint64_t trial) {
    std::uint64_t s = seed;
    const std::uint64_t a = splitMix64(s);
    std::uint64_t t = a ^ (trial * 0xD1B54A32D192ED03ull);
    return splitMix64(t);
}

class Rng {
public:
    explicit Rng(std::uint64_t seed) : state_(seed) {}
    [[nodiscard]] std::uint64_t next() { return splitMix64(state_); }
    /// Uniform in [0, 1) with 53 random bits.
    [[nodiscard]] double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    /// Uniform in [lo, hi).
    [[nodiscard]] double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

private:
    std::uint64_t state_;
};

}  // namespace sim
