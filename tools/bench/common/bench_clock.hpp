// SPDX-License-Identifier: MIT
#pragma once
// Benchmark timing helpers (host only): serialised TSC reads calibrated against steady_clock,
// core pinning, machine description and order statistics.
#include <sched.h>
#include <x86intrin.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace bench {

inline std::uint64_t ticksBegin() {
    _mm_lfence();
    const std::uint64_t t = __rdtsc();
    _mm_lfence();
    return t;
}

inline std::uint64_t ticksEnd() {
    unsigned aux = 0;
    const std::uint64_t t = __rdtscp(&aux);
    _mm_lfence();
    return t;
}

/// TSC ticks per nanosecond, measured over ~200 ms against steady_clock.
inline double ticksPerNs() {
    const auto c0 = std::chrono::steady_clock::now();
    const std::uint64_t t0 = ticksBegin();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto c1 = std::chrono::steady_clock::now();
    const std::uint64_t t1 = ticksEnd();
    const double ns = double(std::chrono::duration_cast<std::chrono::nanoseconds>(c1 - c0).count());
    return double(t1 - t0) / ns;
}

/// Median cost of an empty timed region, in ticks (subtracted from every sample).
inline double timerOverheadTicks() {
    std::vector<double> v(20000);
    for (auto& x : v) {
        const auto a = ticksBegin();
        const auto b = ticksEnd();
        x = double(b - a);
    }
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

/// A calibrated TSC: converts a timed region's ticks to nanoseconds, the empty region's cost
/// taken out.
struct TscTimer {
    double ticksPerNs = 1.0;
    double overheadTicks = 0.0;

    [[nodiscard]] double ns(std::uint64_t t0, std::uint64_t t1) const {
        return std::max(0.0, (double(t1 - t0) - overheadTicks) / ticksPerNs);
    }
    /// A long region (many calls), with no overhead to take out.
    [[nodiscard]] double spanNs(std::uint64_t t0, std::uint64_t t1) const { return double(t1 - t0) / ticksPerNs; }
};

/// Measures ticksPerNs, then timerOverheadTicks.
inline TscTimer calibrateTsc() {
    TscTimer timer;
    timer.ticksPerNs = ticksPerNs();
    timer.overheadTicks = timerOverheadTicks();
    return timer;
}

/// Pins the calling thread to one core (the last one, away from most interrupts).
inline int pinToCore() {
    const int n = int(std::thread::hardware_concurrency());
    const int core = n > 0 ? n - 1 : 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(core, &set);
    return sched_setaffinity(0, sizeof set, &set) == 0 ? core : -1;
}

inline std::string machineDescription() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    }
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical cores";
}

struct Summary {
    double min = 0, median = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
    std::size_t count = 0;
};

/// Order statistics of samples (sorted in place).
inline Summary summarise(std::vector<double>& samples) {
    Summary s;
    if (samples.empty()) return s;
    std::sort(samples.begin(), samples.end());
    auto at = [&](double q) { return samples[std::min(samples.size() - 1, std::size_t(q * double(samples.size())))]; };
    s.count = samples.size();
    s.min = samples.front();
    s.median = at(0.5);
    s.p99 = at(0.99);
    s.p999 = at(0.999);
    s.max = samples.back();
    double sum = 0;
    for (double x : samples) sum += x;
    s.mean = sum / double(samples.size());
    return s;
}

}  // namespace bench
