// SPDX-License-Identifier: MIT
// ImperfectOdometry against independent oracles: SimulatedPlant::read for the perfect case, an
// analytic trajectory for the latency, sample statistics for the noise, the renewal-process
// expectation for the drop-outs, and a re-implementation of the documented random stream.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hal_host/clocks.hpp"
#include "hal_host/imperfect_odometry.hpp"
#include "hal_host/simulated_plant.hpp"

namespace {

using hal::Status;
using hal::host::ImperfectOdometry;
using hal::host::OdometryImperfections;
using hal::host::PlantState;
using hal::host::SimClock;

// An arbitrary smooth trajectory, evaluated independently of the wrapper.
PlantState truthAt(std::uint64_t tUs) {
    const double t = static_cast<double>(tUs) * 1e-6;
    return PlantState{1.0 + 0.8 * t, -0.5 + 0.3 * t * t, 0.8 + 0.1 * t, 0.2 + 0.4 * t};
}

bool sameSample(const hal::OdomSample& a, const hal::OdomSample& b) {
    return a.state.x == b.state.x && a.state.y == b.state.y && a.state.v == b.state.v &&
           a.state.theta == b.state.theta && a.timestampUs == b.timestampUs && a.valid == b.valid;
}

struct Moments {
    double n = 0, sum = 0, sum2 = 0;
    void add(double e) {
        n += 1;
        sum += e;
        sum2 += e * e;
    }
    [[nodiscard]] double mean() const { return sum / n; }
    [[nodiscard]] double sd() const { return std::sqrt((sum2 - sum * sum / n) / (n - 1)); }
};

// The stream the header documents: SplitMix64, 53-bit uniforms, Marsaglia's polar method; the
// noise stream is the first SplitMix64 output of the seed.
std::uint64_t splitMix64(std::uint64_t& s) {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
double uniform01(std::uint64_t& s) { return static_cast<double>(splitMix64(s) >> 11) * 0x1.0p-53; }
void polar(std::uint64_t& s, double& g0, double& g1) {
    for (;;) {
        const double u = 2.0 * uniform01(s) - 1.0;
        const double v = 2.0 * uniform01(s) - 1.0;
        const double r = u * u + v * v;
        if (r < 1.0 && r > 0.0) {
            const double f = std::sqrt(-2.0 * std::log(r) / r);
            g0 = u * f;
            g1 = v * f;
            return;
        }
    }
}

}  // namespace

TEST_CASE("imperfect odometry: perfect() reads exactly what SimulatedPlant::read reports") {
    CHECK(ImperfectOdometry::validate(OdometryImperfections{}).empty());
    SimClock clock(1000);
    ImperfectOdometry odo(OdometryImperfections{}, clock);
    CHECK(odo.perfect());
    hal::OdomSample out;
    CHECK(odo.read(out) == Status::NotReady);  // nothing recorded yet

    const PlantState states[] = {{0.1, -0.2, 0.3, 0.4},
                                 {1.0 / 3.0, 2.0 / 3.0, -0.7, 7.5},
                                 {-12.345678901, 3.3e-9, 1e-12, -9.0},
                                 {5.0, 5.0, 0.0, M_PI},
                                 {0.0, 0.0, 0.0, -3.0 * M_PI}};
    for (const PlantState& s : states) {
        clock.advance(5000);
        odo.record(clock.nowUs(), s);
        SimClock plantClock(clock.nowUs());
        hal::host::SimulatedPlant plant(s, plantClock, 1);
        hal::OdomSample ref;
        REQUIRE(plant.read(ref) == Status::Ok);
        REQUIRE(odo.read(out) == Status::Ok);
        CHECK(sameSample(out, ref));
        CHECK(out.state.x == static_cast<float>(s.x));  // and the plant is right too
    }
    // The newest sample at or before now, even when the simulator records ahead of its clock.
    odo.record(clock.nowUs() + 1000, PlantState{9, 9, 9, 0});
    REQUIRE(odo.read(out) == Status::Ok);
    CHECK(out.state.x == 0.0f);
    CHECK(out.timestampUs == clock.nowUs());
    CHECK(odo.counters().maxAgeUs == 0);

    // Any one non-zero imperfection makes it imperfect; the drop-out mean and the seed do not.
    OdometryImperfections imp;
    imp.dropoutMeanS = 1.0;
    imp.seed = 99;
    CHECK(ImperfectOdometry(imp, clock).perfect());
    double OdometryImperfections::*fields[] = {&OdometryImperfections::positionSigmaM,
                                               &OdometryImperfections::headingSigmaRad,
                                               &OdometryImperfections::speedSigmaMps, &OdometryImperfections::latencyS,
                                               &OdometryImperfections::dropoutProbability};
    for (auto field : fields) {
        OdometryImperfections one;
        one.*field = 0.01;
        CHECK_FALSE(ImperfectOdometry(one, clock).perfect());
    }
}

TEST_CASE("imperfect odometry: latency returns the truth measured latency ago, stamped with that time") {
    for (const std::uint64_t latencyUs : {30000u, 32000u}) {
        CAPTURE(latencyUs);
        OdometryImperfections imp;
        imp.latencyS = static_cast<double>(latencyUs) * 1e-6;
        SimClock clock;
        ImperfectOdometry odo(imp, clock);
        CHECK_FALSE(odo.perfect());
        const std::uint64_t stepUs = 5000;
        odo.record(0, truthAt(0));
        std::uint64_t recordedUs = 0;
        int ok = 0;
        for (std::uint64_t nowUs = 0; nowUs <= 400000; nowUs += 1000) {
            clock.set(nowUs);
            // Like the simulator: the plant's sub-steps up to the next tick are recorded first.
            while (recordedUs + stepUs <= nowUs + 10000) {
                recordedUs += stepUs;
                odo.record(recordedUs, truthAt(recordedUs));
            }
            hal::OdomSample out;
            out.timestampUs = 777;
            const Status st = odo.read(out);
            if (nowUs < latencyUs) {
                CHECK(st == Status::NotReady);
                CHECK(out.timestampUs == 777u);  // untouched
                continue;
            }
            REQUIRE(st == Status::Ok);
            ++ok;
            const std::uint64_t expectUs = (nowUs - latencyUs) / stepUs * stepUs;  // newest at or before
            const PlantState truth = truthAt(expectUs);
            CHECK(out.timestampUs == expectUs);
            CHECK(out.valid);
            CHECK(out.state.x == static_cast<float>(truth.x));
            CHECK(out.state.y == static_cast<float>(truth.y));
            CHECK(out.state.v == static_cast<float>(truth.v));
            CHECK(out.state.theta == static_cast<float>(truth.theta));
            CHECK(nowUs - out.timestampUs >= latencyUs);
            CHECK(nowUs - out.timestampUs < latencyUs + stepUs);
            // Bounded: latency / step samples, plus the one at the target and those recorded ahead.
            CHECK(odo.historySize() <= latencyUs / stepUs + 1 + 10000 / stepUs + 1);
        }
        CHECK(ok == static_cast<int>((400000 - latencyUs) / 1000 + 1));
        // Reads every 1 ms, samples every 5 ms: the age runs from latency to latency + 4 ms.
        CHECK(odo.counters().maxAgeUs == latencyUs + stepUs - 1000);
        CHECK(odo.counters().notReadyReads == latencyUs / 1000);
    }
}

TEST_CASE("imperfect odometry: history stays bounded when the clock does not follow the records") {
    OdometryImperfections imp;
    imp.latencyS = 0.03;
    SimClock clock;
    ImperfectOdometry odo(imp, clock);
    for (std::uint64_t t = 0; t <= 20'000'000; t += 5000) odo.record(t, truthAt(t));
    CHECK(odo.historySize() <= (1'000'000 + 30000) / 5000 + 2);
    odo.record(10, truthAt(10));  // earlier than the newest: rejected
    CHECK(odo.counters().rejectedRecords == 1);
}

TEST_CASE("imperfect odometry: Gaussian noise statistics, independence and determinism") {
    OdometryImperfections imp;
    imp.positionSigmaM = 0.1;
    imp.headingSigmaRad = 0.05;
    imp.speedSigmaMps = 0.2;
    imp.seed = 12345;
    SimClock clock;
    ImperfectOdometry odo(imp, clock);
    const PlantState truth{1.0, -2.0, 0.5, 0.3};
    odo.record(0, truth);
    const int n = 20000;
    Moments ex, ey, eth, ev;
    double sxy = 0;
    int within[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
        clock.advance(1000);
        hal::OdomSample out;
        REQUIRE(odo.read(out) == Status::Ok);
        CHECK(out.timestampUs == 0u);
        const double e[4] = {out.state.x - truth.x, out.state.y - truth.y, out.state.theta - truth.theta,
                             out.state.v - truth.v};
        ex.add(e[0]);
        ey.add(e[1]);
        eth.add(e[2]);
        ev.add(e[3]);
        sxy += e[0] * e[1];
        const double sig[4] = {imp.positionSigmaM, imp.positionSigmaM, imp.headingSigmaRad, imp.speedSigmaMps};
        for (int k = 0; k < 4; ++k) within[k] += std::fabs(e[k]) < sig[k] ? 1 : 0;
    }
    const struct {
        const char* name;
        const Moments& m;
        double sigma;
    } axes[] = {{"x", ex, imp.positionSigmaM},
                {"y", ey, imp.positionSigmaM},
                {"theta", eth, imp.headingSigmaRad},
                {"v", ev, imp.speedSigmaMps}};
    for (int k = 0; k < 4; ++k) {
        CAPTURE(axes[k].name);
        CHECK(std::fabs(axes[k].m.mean()) < 3.0 * axes[k].sigma / std::sqrt(n));
        CHECK(std::fabs(axes[k].m.sd() / axes[k].sigma - 1.0) < 0.03);
        // Gaussian, not merely the right variance: P(|e| < sigma) = erf(1/sqrt 2), within 3 SE.
        const double p1 = std::erf(1.0 / std::sqrt(2.0));
        CHECK(std::fabs(within[k] / static_cast<double>(n) - p1) < 3.0 * std::sqrt(p1 * (1 - p1) / n));
    }
    const double r = (sxy / n - ex.mean() * ey.mean()) / (ex.sd() * ey.sd());
    CHECK(std::fabs(r) < 0.03);

    // The documented stream, re-implemented: noise state = first SplitMix64 output of the seed,
    // two polar pairs per Ok read, (x, y) then (theta, v).
    {
        SimClock c2;
        ImperfectOdometry a(imp, c2);
        a.record(0, truth);
        std::uint64_t seedState = imp.seed;
        std::uint64_t s = splitMix64(seedState);
        for (int i = 0; i < 100; ++i) {
            double gx, gy, gth, gv;
            polar(s, gx, gy);
            polar(s, gth, gv);
            hal::OdomSample out;
            REQUIRE(a.read(out) == Status::Ok);
            CHECK(out.state.x == static_cast<float>(truth.x + imp.positionSigmaM * gx));
            CHECK(out.state.y == static_cast<float>(truth.y + imp.positionSigmaM * gy));
            CHECK(out.state.theta == static_cast<float>(truth.theta + imp.headingSigmaRad * gth));
            CHECK(out.state.v == static_cast<float>(truth.v + imp.speedSigmaMps * gv));
        }
    }

    // Same seed: identical sequences (drop-outs included); another seed: a different one.
    imp.dropoutProbability = 0.05;
    auto sequence = [&](std::uint64_t seed) {
        OdometryImperfections i2 = imp;
        i2.seed = seed;
        SimClock c;
        ImperfectOdometry o(i2, c);
        o.record(0, truth);
        std::vector<hal::OdomSample> seq;
        for (int i = 0; i < 2000; ++i) {
            c.advance(1000);
            hal::OdomSample out;
            out.timestampUs = 1;  // marks NotReady (Ok reads are stamped 0)
            (void)o.read(out);
            seq.push_back(out);
        }
        return seq;
    };
    const auto s1 = sequence(7);
    const auto s2 = sequence(7);
    const auto s3 = sequence(8);
    bool same = true;
    bool differ = false;
    for (std::size_t i = 0; i < s1.size(); ++i) {
        same = same && sameSample(s1[i], s2[i]);
        differ = differ || !sameSample(s1[i], s3[i]);
    }
    CHECK(same);
    CHECK(differ);
}

TEST_CASE("imperfect odometry: heading noise wraps to -pi..pi (pi excluded) around the seam") {
    OdometryImperfections imp;
    imp.headingSigmaRad = 0.05;
    SimClock clock;
    ImperfectOdometry odo(imp, clock);
    odo.record(0, PlantState{0, 0, 0, M_PI - 0.01 + 6.0 * M_PI});
    Moments e;
    int wrapped = 0;
    for (int i = 0; i < 5000; ++i) {
        clock.advance(1000);
        hal::OdomSample out;
        REQUIRE(odo.read(out) == Status::Ok);
        const double th = out.state.theta;
        CHECK(th >= -static_cast<double>(static_cast<float>(M_PI)));
        CHECK(th <= static_cast<double>(static_cast<float>(M_PI)));
        wrapped += th < 0 ? 1 : 0;
        e.add(std::remainder(th - (M_PI - 0.01), 2.0 * M_PI));
    }
    CHECK(wrapped > 0);  // noise did cross the seam
    CHECK(std::fabs(e.mean()) < 3.0 * 0.05 / std::sqrt(5000.0));
    CHECK(std::fabs(e.sd() / 0.05 - 1.0) < 0.05);
}

TEST_CASE("imperfect odometry: drop-out fraction and length match the renewal process") {
    // Reads every T. A read outside a drop-out starts one with probability p; it lasts L ~ Exp(mean)
    // and drops the reads at now + kT for kT < L, k >= 0: N = max(1, ceil(L/T)) reads, geometric,
    // P(N > k) = exp(-kT/mean), E[N] = 1/(1 - exp(-T/mean)). Between drop-outs, the Ok reads
    // before the next start are geometric with mean (1-p)/p (the starting read is itself dropped).
    // A run of consecutive NotReady reads holds a geometric number of drop-outs, mean 1/(1-p).
    struct Case {
        double p, meanS, periodS;
    };
    for (const Case c : {Case{0.02, 0.05, 0.001}, Case{0.01, 0.2, 0.01}, Case{0.1, 0.0, 0.01}}) {
        CAPTURE(c.p);
        CAPTURE(c.meanS);
        OdometryImperfections imp;
        imp.dropoutProbability = c.p;
        imp.dropoutMeanS = c.meanS;
        imp.seed = 2024;
        REQUIRE(ImperfectOdometry::validate(imp).empty());
        SimClock clock;
        ImperfectOdometry odo(imp, clock);
        const PlantState truth{1, 2, 3, 0.5};
        odo.record(0, truth);
        const std::uint64_t periodUs = static_cast<std::uint64_t>(std::llround(c.periodS * 1e6));
        const int n = 1'000'000;
        int dropped = 0;
        int runs = 0;
        bool prevDropped = false;
        for (int i = 0; i < n; ++i) {
            hal::OdomSample out;
            out.state.x = -1.0f;
            const Status st = odo.read(out);
            const bool d = st == Status::NotReady;
            if (d) {
                CHECK(out.state.x == -1.0f);  // untouched
            }
            dropped += d ? 1 : 0;
            runs += (d && !prevDropped) ? 1 : 0;
            prevDropped = d;
            clock.advance(periodUs);
        }
        const double q = c.meanS > 0 ? 1.0 - std::exp(-c.periodS / c.meanS) : 1.0;
        const double eN = 1.0 / q;
        const double eGap = (1.0 - c.p) / c.p;
        const double expectFraction = eN / (eN + eGap);
        // Standard error of a renewal-reward ratio over n / E[cycle] cycles.
        const double varN = (1.0 - q) / (q * q);
        const double varGap = (1.0 - c.p) / (c.p * c.p);
        const double f = expectFraction;
        const double cycles = n / (eN + eGap);
        const double se = std::sqrt(((1 - f) * (1 - f) * varN + f * f * varGap) / cycles) / (eN + eGap);
        const double fraction = dropped / static_cast<double>(n);
        CHECK(std::fabs(fraction - expectFraction) < 4.0 * se);
        CHECK(odo.counters().reads == static_cast<std::uint64_t>(n));
        CHECK(odo.counters().droppedReads == static_cast<std::uint64_t>(dropped));
        CHECK(odo.counters().notReadyReads == 0u);

        // Mean length per drop-out, in reads: from the counters and from the observed runs.
        const double perDropout = static_cast<double>(dropped) / static_cast<double>(odo.counters().dropouts);
        const double perRun = static_cast<double>(dropped) / runs;
        const double seN = std::sqrt(varN / static_cast<double>(odo.counters().dropouts));
        CHECK(std::fabs(perDropout - eN) < 4.0 * seN + 1e-12);
        CHECK(std::fabs(perRun * (1.0 - c.p) - eN) < 4.0 * seN / (1.0 - c.p) + 0.02 * eN);
        if (c.meanS > 0) {
            // In seconds: E[N] T = mean + T/2 + O(T^2/mean), within 10 % of the mean when T << mean.
            CHECK(std::fabs(perDropout * c.periodS / c.meanS - 1.0) < 0.10);
        } else {
            CHECK(perDropout == 1.0);  // at least one read
        }
    }
}

TEST_CASE("imperfect odometry: drop-outs follow the read times, not the noise") {
    OdometryImperfections a;
    a.dropoutProbability = 0.05;
    a.seed = 5;
    OdometryImperfections b = a;
    b.positionSigmaM = 0.3;
    b.latencyS = 0.002;
    SimClock clock;
    ImperfectOdometry oa(a, clock);
    ImperfectOdometry ob(b, clock);
    oa.record(0, PlantState{});
    ob.record(0, PlantState{});
    int dropped = 0;
    for (int i = 0; i < 5000; ++i) {
        clock.advance(1000);
        hal::OdomSample out;
        // Dropped reads only (b is also NotReady for its first 2 ms: latency).
        const std::uint64_t beforeA = oa.counters().droppedReads;
        const std::uint64_t beforeB = ob.counters().droppedReads;
        (void)oa.read(out);
        (void)ob.read(out);
        const bool da = oa.counters().droppedReads != beforeA;
        const bool db = ob.counters().droppedReads != beforeB;
        CHECK(da == db);
        dropped += da ? 1 : 0;
    }
    CHECK(dropped > 0);
}

TEST_CASE("imperfect odometry: validate names the bad field") {
    struct Bad {
        double OdometryImperfections::*field;
        double value;
        const char* name;
    };
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Bad bads[] = {{&OdometryImperfections::positionSigmaM, -0.1, "position_sigma_m"},
                        {&OdometryImperfections::positionSigmaM, nan, "position_sigma_m"},
                        {&OdometryImperfections::headingSigmaRad, -1e-9, "heading_sigma_rad"},
                        {&OdometryImperfections::headingSigmaRad, inf, "heading_sigma_rad"},
                        {&OdometryImperfections::speedSigmaMps, -2.0, "speed_sigma_mps"},
                        {&OdometryImperfections::speedSigmaMps, -inf, "speed_sigma_mps"},
                        {&OdometryImperfections::latencyS, -0.001, "latency_s"},
                        {&OdometryImperfections::latencyS, 1.0001, "latency_s"},
                        {&OdometryImperfections::latencyS, nan, "latency_s"},
                        {&OdometryImperfections::dropoutProbability, -0.1, "dropout_probability"},
                        {&OdometryImperfections::dropoutProbability, 1.0, "dropout_probability"},
                        {&OdometryImperfections::dropoutProbability, inf, "dropout_probability"},
                        {&OdometryImperfections::dropoutMeanS, -0.05, "dropout_mean_s"},
                        {&OdometryImperfections::dropoutMeanS, nan, "dropout_mean_s"}};
    for (const Bad& bad : bads) {
        OdometryImperfections imp;
        imp.*bad.field = bad.value;
        const std::string msg = ImperfectOdometry::validate(imp);
        CAPTURE(msg);
        CAPTURE(bad.value);
        CHECK(msg.find(bad.name) != std::string::npos);
        CHECK(msg.find('\n') == std::string::npos);
    }
    // The edges that are allowed.
    OdometryImperfections ok;
    ok.latencyS = 1.0;
    ok.dropoutProbability = 0.999;
    ok.dropoutMeanS = 0.0;
    ok.positionSigmaM = 5.0;
    CHECK(ImperfectOdometry::validate(ok).empty());
}
