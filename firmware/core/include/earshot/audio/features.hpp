// SPDX-License-Identifier: MIT
#pragma once
// Streaming building blocks of the jackhammer detectors. Fixed capacities, no heap, float only,
// constant cost per push (independent of how long the stream has run).
#include <algorithm>
#include <array>
#include <cstdint>

namespace earshot::audio {

namespace detail {
inline constexpr float kTinyVariance = 1e-20f;  // below this a window has no variance at all
inline constexpr float kFlatRelative = 1e-4f;   // variance below this fraction of the sums is rounding residue
}  // namespace detail

/// Sliding window of the last `window` values kept sorted, for an exact rolling median or any
/// quantile. Push is O(log n) search plus one bounded memmove of at most Capacity floats.
template <int Capacity>
class SlidingQuantile {
    static_assert(Capacity >= 1);

public:
    /// window is clamped to [1, Capacity].
    explicit SlidingQuantile(int window = Capacity) { setWindow(window); }

    void setWindow(int window) {
        window_ = window < 1 ? 1 : (window > Capacity ? Capacity : window);
        clear();
    }
    void clear() {
        count_ = 0;
        head_ = 0;
        sortedCount_ = 0;
    }
    [[nodiscard]] int size() const { return count_; }
    [[nodiscard]] int window() const { return window_; }
    [[nodiscard]] bool full() const { return count_ == window_; }

    /// Adds a value; the oldest one leaves once the window is full. Values must be finite.
    /// When full, the sorted view is updated with one shift between the old and the new value's
    /// positions (short for slowly varying data such as frame levels).
    void push(float value) {
        if (count_ == window_) {
            const float oldest = ring_[static_cast<std::size_t>(head_)];
            replaceSorted(oldest, value);
        } else {
            ++count_;
            insertSorted(value);
        }
        ring_[static_cast<std::size_t>(head_)] = value;
        head_ = head_ + 1 == window_ ? 0 : head_ + 1;
    }

    /// Median of the window (mean of the two middle values for an even count); 0 when empty.
    [[nodiscard]] float median() const {
        if (count_ == 0) {
            return 0.0f;
        }
        const int mid = count_ / 2;
        if ((count_ & 1) != 0) {
            return sorted_[static_cast<std::size_t>(mid)];
        }
        return 0.5f * (sorted_[static_cast<std::size_t>(mid - 1)] + sorted_[static_cast<std::size_t>(mid)]);
    }

    /// Lower empirical quantile: the value of rank floor(q * (n - 1)) (q in [0, 1]); 0 when empty.
    [[nodiscard]] float quantile(float q) const {
        if (count_ == 0) {
            return 0.0f;
        }
        const float qc = q < 0.0f ? 0.0f : (q > 1.0f ? 1.0f : q);
        const int rank = static_cast<int>(qc * static_cast<float>(count_ - 1));
        return sorted_[static_cast<std::size_t>(rank)];
    }

private:
    // First index whose value is >= v (sorted_ is ascending over [0, sortedCount)).
    [[nodiscard]] int lowerBound(float v, int n) const {
        int lo = 0;
        int hi = n;
        while (lo < hi) {
            const int mid = (lo + hi) / 2;
            if (sorted_[static_cast<std::size_t>(mid)] < v) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        return lo;
    }
    void replaceSorted(float oldValue, float newValue) {
        const int n = sortedCount_;
        int posOld = lowerBound(oldValue, n);
        posOld = posOld >= n ? n - 1 : posOld;  // cannot happen for finite values; stays in bounds regardless
        const int posNew = lowerBound(newValue, n);
        float* v = sorted_.data();
        // Shift only the values between the two positions by one (a memmove), then drop the new
        // value into the gap.
        if (posNew > posOld) {
            std::copy(v + posOld + 1, v + posNew, v + posOld);
            v[posNew - 1] = newValue;
        } else {
            std::copy_backward(v + posNew, v + posOld, v + posOld + 1);
            v[posNew] = newValue;
        }
    }
    void insertSorted(float value) {
        const int n = sortedCount_;
        const int pos = lowerBound(value, n);
        float* v = sorted_.data();
        std::copy_backward(v + pos, v + n, v + n + 1);
        v[pos] = value;
        sortedCount_ = n + 1;
    }

    std::array<float, Capacity> ring_{};
    std::array<float, Capacity> sorted_{};
    int window_ = Capacity;
    int count_ = 0;
    int head_ = 0;  // next write position in ring_ (also the oldest value once full)
    int sortedCount_ = 0;
};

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
        window_ = window < 2 ? 2 : (window > WindowCapacity ? WindowCapacity : window);
        int lagLimit = window_ - 1 < LagCapacity ? window_ - 1 : LagCapacity;
        maxLag_ = maxLag < 1 ? 1 : (maxLag > lagLimit ? lagLimit : maxLag);
        reset();
    }
    void reset() {
        count_ = 0;
        head_ = 0;
        live_ = Sums{};
        fresh_ = Sums{};
        freshPushes_ = 0;
    }
    [[nodiscard]] int size() const { return count_; }
    [[nodiscard]] int window() const { return window_; }
    [[nodiscard]] int maxLag() const { return maxLag_; }
    [[nodiscard]] bool full() const { return count_ == window_; }

    void push(float value) {
        if (count_ == 0 && freshPushes_ == 0) {
            live_.ref = value;  // first value of the stream: a reference near the data
            fresh_.ref = value;
        }
        if (count_ == window_) {
            dropOldest(live_);
        }
        // The new value pairs with the tau-th newest stored value.
        addNewest(live_, value, count_ < window_ ? count_ : window_ - 1);
        addNewest(fresh_, value, freshPushes_);
        ++freshPushes_;
        store(value);
        if (freshPushes_ >= window_) {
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
        const int n = count_;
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
        const float num = s.c[static_cast<std::size_t>(tau)] - mean * (a + b) +
                          static_cast<float>(n - tau) * mean * mean;
        return num / denom;
    }

    /// max rho(tau) over lagMin <= tau <= lagMax (clamped to [1, maxLag]) in O(lagMax): the
    /// head/tail sums grow with tau instead of being recomputed per lag. -1 if no lag is valid.
    [[nodiscard]] float maxRho(int lagMin, int lagMax) const {
        const int n = count_;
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
    [[nodiscard]] float at(int i) const {
        int idx = head_ - count_ + i;
        if (idx < 0) {
            idx += window_;
        }
        return ring_[static_cast<std::size_t>(idx)];
    }

private:
    struct Sums {
        float ref = 0.0f;  // values enter the sums as (value - ref)
        float s1 = 0.0f;
        float s2 = 0.0f;
        int n = 0;
        std::array<float, LagCapacity + 1> c{};  // c[tau] = sum of products at lag tau
    };
    // The tau-th newest stored value (tau = 1 is the newest).
    [[nodiscard]] float newest(int tau) const {
        int idx = head_ - tau;
        if (idx < 0) {
            idx += window_;
        }
        return ring_[static_cast<std::size_t>(idx)];
    }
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
        const int lags = count_ - 1 < maxLag_ ? count_ - 1 : maxLag_;
        for (int tau = 1; tau <= lags; ++tau) {
            s.c[static_cast<std::size_t>(tau)] -= v * (at(tau) - s.ref);
        }
    }
    void store(float value) {
        ring_[static_cast<std::size_t>(head_)] = value;
        head_ = head_ + 1 == window_ ? 0 : head_ + 1;
        if (count_ < window_) {
            ++count_;
        }
    }

    std::array<float, WindowCapacity> ring_{};
    int window_ = WindowCapacity;
    int maxLag_ = LagCapacity;
    int count_ = 0;
    int head_ = 0;
    Sums live_{};
    Sums fresh_{};
    int freshPushes_ = 0;
};

/// Two-threshold decision with on/off delays, counted in hops. While OFF, z turns ON at the end
/// of the onDelayHops-th consecutive hop whose on-condition holds; while ON, z turns OFF at the
/// end of the offDelayHops-th consecutive hop whose off-condition holds. Anything else holds z.
class DelayedHysteresis {
public:
    DelayedHysteresis() = default;
    DelayedHysteresis(int onDelayHops, int offDelayHops) { configure(onDelayHops, offDelayHops); }
    void configure(int onDelayHops, int offDelayHops) {
        onDelay_ = onDelayHops < 1 ? 1 : onDelayHops;
        offDelay_ = offDelayHops < 1 ? 1 : offDelayHops;
        reset();
    }
    void reset() {
        state_ = 0;
        run_ = 0;
    }
    /// One hop. Returns the state after it.
    std::uint8_t step(bool onCondition, bool offCondition) {
        const bool toward = state_ == 0 ? onCondition : offCondition;
        if (!toward) {
            run_ = 0;
            return state_;
        }
        ++run_;
        if (run_ >= (state_ == 0 ? onDelay_ : offDelay_)) {
            state_ = state_ == 0 ? 1 : 0;
            run_ = 0;
        }
        return state_;
    }
    /// Forces a state (used when the fail-safe hands control back).
    void force(std::uint8_t state) {
        state_ = state != 0 ? 1 : 0;
        run_ = 0;
    }
    [[nodiscard]] std::uint8_t state() const { return state_; }
    [[nodiscard]] int onDelayHops() const { return onDelay_; }
    [[nodiscard]] int offDelayHops() const { return offDelay_; }

private:
    int onDelay_ = 1;
    int offDelay_ = 1;
    int run_ = 0;
    std::uint8_t state_ = 0;
};

/// Direct-form-I biquad (float). Coefficients normalised so a0 = 1.
struct Biquad {
    float b0 = 1.0f, b1 = 0.0f, b2 = 0.0f, a1 = 0.0f, a2 = 0.0f;
    float x1 = 0.0f, x2 = 0.0f, y1 = 0.0f, y2 = 0.0f;

    [[nodiscard]] float step(float x) {
        const float y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
        x2 = x1;
        x1 = x;
        y2 = y1;
        y1 = y;
        return y;
    }
    void clearState() { x1 = x2 = y1 = y2 = 0.0f; }
    /// Second-order Butterworth high-pass (RBJ cookbook, Q = 1/sqrt 2).
    static Biquad highPass(float cutoffHz, float sampleRateHz);
};

}  // namespace earshot::audio
