// SPDX-License-Identifier: MIT
#pragma once
// The control period: the one source of every duration the loop derives per tick (the filter's
// velocity command and braking, the governor's rate step, the resolver's timers, the loop's
// overrun and slip checks) and of the audio samples that arrive in a given time.
#include <cstdint>

namespace earshot {

class ControlPeriod {
public:
    static constexpr std::uint32_t kDefaultUs = 100000;  ///< the paper's 0.1 s

    /// A period of `us` microseconds; 0 is not a period and gives the default.
    constexpr explicit ControlPeriod(std::uint32_t us = kDefaultUs) : us_(us == 0u ? kDefaultUs : us) {}

    [[nodiscard]] constexpr std::uint32_t us() const { return us_; }
    /// The period in seconds: us / 1e6 in float, correctly rounded for periods below 2^24 us
    /// (16.8 s; every control period), within one float ulp above.
    [[nodiscard]] constexpr float seconds() const { return static_cast<float>(us_) / 1.0e6f; }

private:
    std::uint32_t us_;
};

/// How many samples of a `rateHz` stream have arrived `timeUs` after its start (floor). Exact
/// while timeUs * rateHz < 2^64 (at 48 kHz: 12 years of stream time).
[[nodiscard]] constexpr std::uint64_t samplesArrivedBy(std::uint64_t timeUs, std::uint32_t rateHz) {
    return timeUs * static_cast<std::uint64_t>(rateHz) / 1000000u;
}

}  // namespace earshot
