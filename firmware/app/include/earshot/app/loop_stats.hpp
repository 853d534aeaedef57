// SPDX-License-Identifier: MIT
#pragma once
// Loop timing statistics: count, min, max and a Welford running mean/variance, for the
// execution time of a tick and for the interval between tick starts. Fixed size, no heap.
#include <cstdint>

namespace earshot::app {

/// Running min/max/mean/variance of a non-negative duration [us]. Welford's update keeps the
/// variance accurate in float for millions of samples of similar magnitude.
class DurationStats {
public:
    void add(std::uint32_t durationUs);
    void reset() { *this = DurationStats{}; }

    [[nodiscard]] std::uint32_t count() const { return count_; }
    [[nodiscard]] std::uint32_t minUs() const { return count_ == 0 ? 0u : min_; }
    [[nodiscard]] std::uint32_t maxUs() const { return max_; }
    [[nodiscard]] float meanUs() const { return mean_; }
    /// Sample variance [us^2] (n - 1 in the denominator); 0 below two samples.
    [[nodiscard]] float varianceUs2() const;

private:
    std::uint32_t count_ = 0;
    std::uint32_t min_ = 0xffffffffu;
    std::uint32_t max_ = 0;
    float mean_ = 0.0f;
    float m2_ = 0.0f;
};

struct LoopStats {
    DurationStats execution;     ///< time from tick start to command written
    DurationStats period;        ///< time between consecutive tick starts
    std::uint32_t overruns = 0;  ///< ticks whose execution took longer than the period
    std::uint32_t slips = 0;     ///< tick starts later than 1.5 periods after the previous one
};

}  // namespace earshot::app
