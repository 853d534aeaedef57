// SPDX-License-Identifier: MIT
#pragma once
// Sliding-window autocorrelation of a stream. Fixed capacity, no heap, bounded cost per push
// (independent of how long the stream has run).
#include <array>
#include <cstddef>

#include "earshot/container/ring.hpp"

namespace earshot::audio {

namespace detail {
inline constexpr float kTinyVariance = 1e-20f;  // below this a window has no variance at all
inline constexpr float kFlatRelative = 1e-4f;   // variance below this fraction of the sums is rounding residue
}  // namespace detail

/// Normalised autocorrelation over a sliding boxcar window of the last K values, as the paper
/// writes it: rho(tau) = sum_{t=1}^{K-tau} (e_t - m)(e_{t+tau} - m) / sum_{t=1}^{K} (e_t - m)^2,
/// m the window mean. Lag sums are updated in O(maxLag) per push (add the new pairs, drop the
/// old ones). Float drift is bounded by rebuilding a second set of sums over each window
/// ("epoch") and swapping it in when it covers the whole window; each set works on values minus
/// its own reference (the window mean at its start), which avoids cancellation.
template <int WindowCapacity, int LagCapacity>
class SlidingAutocorr {
    static_assert(WindowCapacity > LagCapacity && LagCapacity >= 1);

public:
    SlidingAutocorr() = default;
    SlidingAutocorr(int window, int maxLag) { configure(window, maxLag); }

    /// window clamped to [2, WindowCapacity], maxLag to [1, min(LagCapacity, window - 1)].
    void configure(int window, int maxLag) {
        const int w = window < 2 ? 2 : (window > WindowCapacity ? WindowCapacity : window);
        ring_.setWindow(w);
        const int lagLimit = w - 1 < LagCapacity ? w - 1 : LagCapacity;
        maxLag_ = maxLag < 1 ? 1 : (maxLag > lagLimit ? lagLimit : maxLag);
        reset();
    }
    void reset() {
        ring_.clear();
        live_ = Sums{};
        fresh_ = Sums{};
        freshPushes_ = 0;
    }
    [[nodiscard]] int size() const { return ring_.size(); }
    [[nodiscard]] int window() const { return ring_.window(); }
    [[nodiscard]] int maxLag() const { return maxLag_; }
    [[nodiscard]] bool full() const { return ring_.full(); }

    void push(float value) {
        const int count = ring_.size();
        const int window = ring_.window();
        if (count == 0 && freshPushes_ == 0) {
            live_.ref = value;  // first value of the stream: a reference near the data
            fresh_.ref = value;
        }
        if (count == window) {
            dropOldest(live_);
        }
        // The new value pairs with the tau-th newest stored value.
        addNewest(live_, value, count < window ? count : window - 1);
        addNewest(fresh_, value, freshPushes_);
        ++freshPushes_;
        ring_.push(value);
        if (freshPushes_ >= window) {
            // fresh_ now covers exactly the current window: swap it in, start a new epoch.
            live_ = fresh_;
            fresh_ = Sums{};
            fresh_.ref = live_.n > 0 ? live_.s1 / static_cast<float>(live_.n) + live_.ref : 0.0f;
            freshPushes_ = 0;
        }
    }

    /// rho(tau) for 1 <= tau <= maxLag over the values in the window (fewer than K while filling).
    /// 0 when the window holds no variance or fewer than tau + 2 values.
    [[nodiscard]] float rho(int tau) const {
        const int n = ring_.size();
        if (tau < 1 || tau > maxLag_ || n < tau + 2) {
            return 0.0f;
        }
        const Sums& s = live_;
        const float fn = static_cast<float>(n);
        const float mean = s.s1 / fn;  // relative to s.ref
        const float denom = s.s2 - fn * mean * mean;
        // Flat window: the variance is rounding residue of the sums (relative test), not signal.
        if (!(denom > detail::kFlatRelative * s.s2 + detail::kTinyVariance * fn)) {
            return 0.0f;
        }
        // Sums of the first tau and last tau values (relative to ref).
        float head = 0.0f;
        float tail = 0.0f;
        for (int k = 0; k < tau; ++k) {
            head += at(k) - s.ref;
            tail += at(n - 1 - k) - s.ref;
        }
        const float a = s.s1 - tail;  // sum over t = 0 .. n-tau-1
        const float b = s.s1 - head;  // sum over t = tau .. n-1
        const float num =
            s.c[static_cast<std::size_t>(tau)] - mean * (a + b) + static_cast<float>(n - tau) * mean * mean;
        return num / denom;
    }

    /// max rho(tau) over lagMin <= tau <= lagMax (clamped to [1, maxLag]) in O(lagMax): the
    /// head/tail sums grow with tau instead of being recomputed per lag. -1 if no lag is valid.
    [[nodiscard]] float maxRho(int lagMin, int lagMax) const {
        const int n = ring_.size();
        const int hi = lagMax > maxLag_ ? maxLag_ : lagMax;
        const int lo = lagMin < 1 ? 1 : lagMin;
        float best = -1.0f;
        if (n < 3) {
            return best;
        }
        const Sums& s = live_;
        const float fn = static_cast<float>(n);
        const float mean = s.s1 / fn;
        const float denom = s.s2 - fn * mean * mean;
        if (!(denom > detail::kFlatRelative * s.s2 + detail::kTinyVariance * fn)) {
            return lo <= hi ? 0.0f : best;
        }
        float head = 0.0f;
        float tail = 0.0f;
        for (int tau = 1; tau <= hi && tau + 2 <= n; ++tau) {
            head += at(tau - 1) - s.ref;
            tail += at(n - tau) - s.ref;
            if (tau < lo) {
                continue;
            }
            const float num = s.c[static_cast<std::size_t>(tau)] - mean * ((s.s1 - tail) + (s.s1 - head)) +
                              static_cast<float>(n - tau) * mean * mean;
            const float r = num / denom;
            best = r > best ? r : best;
        }
        return best;
    }

    /// Value i of the window, 0 = oldest.
    [[nodiscard]] float at(int i) const { return ring_[i]; }

private:
    struct Sums {
        float ref = 0.0f;  // values enter the sums as (value - ref)
        float s1 = 0.0f;
        float s2 = 0.0f;
        int n = 0;
        std::array<float, LagCapacity + 1> c{};  // c[tau] = sum of products at lag tau
    };
    // The tau-th newest stored value (tau = 1 is the newest).
    [[nodiscard]] float newest(int tau) const { return ring_.fromNewest(tau - 1); }
    void addNewest(Sums& s, float value, int available) {
        const float v = value - s.ref;
        s.s1 += v;
        s.s2 += v * v;
        ++s.n;
        const int lags = available < maxLag_ ? available : maxLag_;
        for (int tau = 1; tau <= lags; ++tau) {
            s.c[static_cast<std::size_t>(tau)] += v * (newest(tau) - s.ref);
        }
    }
    void dropOldest(Sums& s) {
        const float v = at(0) - s.ref;
        s.s1 -= v;
        s.s2 -= v * v;
        --s.n;
        const int count = ring_.size();
        const int lags = count - 1 < maxLag_ ? count - 1 : maxLag_;
        for (int tau = 1; tau <= lags; ++tau) {
            s.c[static_cast<std::size_t>(tau)] -= v * (at(tau) - s.ref);
        }
    }

    Ring<float, WindowCapacity> ring_;
    int maxLag_ = LagCapacity;
    Sums live_{};
    Sums fresh_{};
    int freshPushes_ = 0;
};

}  // namespace earshot::audio
