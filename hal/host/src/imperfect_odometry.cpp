// SPDX-License-Identifier: MIT
#include "hal_host/imperfect_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hal::host {

namespace {

// hal/host may not include sim_host, so its SplitMix64 is repeated here (same constants).
std::uint64_t splitMix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// Uniform in [0, 1) with 53 random bits: exact, no implementation-defined distribution.
double uniform01(std::uint64_t& state) { return static_cast<double>(splitMix64(state) >> 11) * 0x1.0p-53; }

/// Two independent standard normals by Marsaglia's polar method: only sqrt (exact in IEEE) and log
/// from libm, fewer platform-dependent functions than Box-Muller's log, cos and sin.
void gaussianPair(std::uint64_t& state, double& g0, double& g1) {
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
        u = 2.0 * uniform01(state) - 1.0;
        v = 2.0 * uniform01(state) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);  // accepted with probability pi/4 per pass
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    g0 = u * f;
    g1 = v * f;
}

/// Microseconds of a duration in seconds, negative -> 0, capped far beyond any trial (so the
/// conversion to an integer is always defined).
std::uint64_t roundUs(double seconds) {
    return static_cast<std::uint64_t>(std::llround(std::min(std::max(seconds * 1e6, 0.0), 1e15)));
}
/// Rounded up: a read at an integer time t after the start is dropped exactly when t < length.
std::uint64_t ceilUs(double seconds) {
    return static_cast<std::uint64_t>(std::ceil(std::min(std::max(seconds * 1e6, 0.0), 1e15)));
}

// Samples further than this beyond latency behind the newest one are dropped even if the clock
// lags the recorded times: bounds the history however the caller drives the clock.
constexpr std::uint64_t kHistorySlackUs = 1'000'000;

}  // namespace

ImperfectOdometry::ImperfectOdometry(const OdometryImperfections& imperfections, const Clock& clock)
    : imp_(imperfections),
      clock_(clock),
      perfect_(imperfections.positionSigmaM == 0.0 && imperfections.headingSigmaRad == 0.0 &&
               imperfections.speedSigmaMps == 0.0 && imperfections.latencyS == 0.0 &&
               imperfections.dropoutProbability == 0.0),
      latencyUs_(roundUs(imperfections.latencyS)),
      noiseState_(0),
      dropoutState_(0) {
    // Two streams from one seed: the drop-out timeline depends only on the read times, not on how
    // many noise draws the Ok reads consumed.
    std::uint64_t s = imperfections.seed;
    noiseState_ = splitMix64(s);
    dropoutState_ = splitMix64(s);
}

std::string ImperfectOdometry::validate(const OdometryImperfections& imp) {
    struct Field {
        const char* name;
        double value;
    };
    const Field fields[] = {{"position_sigma_m", imp.positionSigmaM},        {"heading_sigma_rad", imp.headingSigmaRad},
                            {"speed_sigma_mps", imp.speedSigmaMps},          {"latency_s", imp.latencyS},
                            {"dropout_probability", imp.dropoutProbability}, {"dropout_mean_s", imp.dropoutMeanS}};
    for (const Field& f : fields) {
        if (!std::isfinite(f.value)) {
            return std::string(f.name) + " must be finite";
        }
    }
    for (const Field& f : fields) {
        if (f.value < 0.0) {
            return std::string(f.name) + " must be >= 0, got " + std::to_string(f.value);
        }
    }
    if (imp.latencyS > 1.0) {
        return "latency_s must be at most 1 s, got " + std::to_string(imp.latencyS);
    }
    if (imp.dropoutProbability >= 1.0) {
        return "dropout_probability must be in [0, 1), got " + std::to_string(imp.dropoutProbability);
    }
    return "";
}

void ImperfectOdometry::prune(std::uint64_t nowUs) {
    // Reads only ever look at or after now - latency (the clock never goes back): keep the newest
    // sample at or before it and everything newer.
    if (nowUs >= latencyUs_) {
        const std::uint64_t target = nowUs - latencyUs_;
        while (history_.size() >= 2 && history_[1].tUs <= target) {
            history_.pop_front();
        }
    }
    while (history_.size() >= 2 && history_.front().tUs + latencyUs_ + kHistorySlackUs < history_.back().tUs) {
        history_.pop_front();
    }
}

void ImperfectOdometry::record(std::uint64_t tUs, const PlantState& truth) {
    if (!history_.empty() && tUs < history_.back().tUs) {
        ++counters_.rejectedRecords;
        return;
    }
    if (!history_.empty() && tUs == history_.back().tUs) {
        history_.back().state = truth;
    } else {
        history_.push_back(Sample{tUs, truth});
    }
    prune(clock_.nowUs());
}

bool ImperfectOdometry::inDropout(std::uint64_t nowUs) {
    if (imp_.dropoutProbability <= 0.0) {
        return false;
    }
    if (dropoutActive_ && nowUs < dropoutEndUs_) {
        return true;
    }
    dropoutActive_ = false;
    if (uniform01(dropoutState_) < imp_.dropoutProbability) {
        // Exponential length; 1 - u is in (0, 1], so the log is finite. The starting read is
        // dropped whatever the length, so a drop-out always costs at least one read.
        const double lengthS = -imp_.dropoutMeanS * std::log(1.0 - uniform01(dropoutState_));
        dropoutActive_ = true;
        dropoutEndUs_ = nowUs + ceilUs(lengthS);
        ++counters_.dropouts;
        return true;
    }
    return false;
}

Status ImperfectOdometry::read(OdomSample& out) {
    const std::uint64_t nowUs = clock_.nowUs();
    ++counters_.reads;
    if (inDropout(nowUs)) {
        ++counters_.droppedReads;
        return Status::NotReady;
    }
    prune(nowUs);
    if (history_.empty() || nowUs < latencyUs_ || history_.front().tUs > nowUs - latencyUs_) {
        ++counters_.notReadyReads;
        return Status::NotReady;
    }
    // prune() left the newest sample at or before now - latency at the front.
    const Sample& sample = history_.front();
    PlantState s = sample.state;
    double theta = 0.0;
    if (perfect_) {
        theta = std::remainder(s.theta, 2.0 * M_PI);  // bit for bit what SimulatedPlant::read reports
    } else {
        double gx = 0.0;
        double gy = 0.0;
        double gTheta = 0.0;
        double gV = 0.0;
        gaussianPair(noiseState_, gx, gy);
        gaussianPair(noiseState_, gTheta, gV);
        // A zero sigma adds nothing (not even turning -0 into +0).
        if (imp_.positionSigmaM > 0.0) {
            s.x += imp_.positionSigmaM * gx;
            s.y += imp_.positionSigmaM * gy;
        }
        if (imp_.headingSigmaRad > 0.0) {
            s.theta += imp_.headingSigmaRad * gTheta;
        }
        if (imp_.speedSigmaMps > 0.0) {
            s.v += imp_.speedSigmaMps * gV;
        }
        theta = std::remainder(s.theta, 2.0 * M_PI);  // [-pi, pi]
        if (theta >= M_PI) {
            theta -= 2.0 * M_PI;  // [-pi, pi)
        }
    }
    out.state.x = static_cast<float>(s.x);
    out.state.y = static_cast<float>(s.y);
    out.state.v = static_cast<float>(s.v);
    out.state.theta = static_cast<float>(theta);
    out.timestampUs = sample.tUs;
    out.valid = true;
    counters_.maxAgeUs = std::max(counters_.maxAgeUs, nowUs - sample.tUs);
    return Status::Ok;
}

}  // namespace hal::host
