// SPDX-License-Identifier: MIT
// Loop-latency benchmark. Records realistic control-step inputs from closed-loop
// simulator episodes (the firmware ControlLoop driving the exact-flow SimulatedPlant, as
// sim::runTrial composes them), then replays them round-robin through SafetyFilter::step and
// times every tick with a serialised TSC, pinned to one core. Also: the QP alone over distinct
// instances (qp_instances.hpp), each audio detector per hop and per second of audio, the
// loop's CPU share at 10 Hz control + 16 kHz audio, and simulator throughput.
// Prints a Markdown report; --json FILE also writes the figures as JSON (atomically).
// A benchmark: it never fails on timing. It exits 1 only if the replay does not reproduce the
// recorded commands bit for bit (the corpus would then not be what the simulator saw).
#include <CLI/CLI.hpp>

#include <sys/utsname.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "bench_json.hpp"
#include "detector_timing.hpp"
#include "earshot/app/control_loop.hpp"
#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "earshot/qp/qp2.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "earshot/testbed/obstacle_field.hpp"
#include "hal_host/atomic_file.hpp"
#include "hal_host/clocks.hpp"
#include "hal_host/simulated_plant.hpp"
#include "qp_instances.hpp"
#include "qp_timing.hpp"
#include "sim/loop_config.hpp"
#include "sim/monte_carlo.hpp"
#include "sim/risk_timeline.hpp"
#include "sim/scenario.hpp"
#include "sim/trial.hpp"

namespace {

using earshot::Vec2f;
namespace safety = earshot::safety;
namespace app = earshot::app;
namespace qp = earshot::qp;
namespace audio = earshot::audio;

// ---------------------------------------------------------------------------------------------
// Recording

/// Captures the telemetry record of the tick in progress (state, risk, waypoint, outputs).
class RecordingTelemetry final : public hal::Telemetry {
public:
    RecordingTelemetry() = default;
    ~RecordingTelemetry() = default;
    hal::Status publish(const hal::TelemetryRecord& record) override {
        record_ = record;
        u_ = record.u;
        return hal::Status::Ok;
    }
    [[nodiscard]] const hal::TelemetryRecord& record() const { return record_; }
    [[nodiscard]] const Vec2f& u() const { return u_; }

private:
    hal::TelemetryRecord record_{};
    Vec2f u_ = Vec2f::Zero();
};

/// One filtered tick as the loop's filter saw it: its inputs, and its world (an index into
/// Corpus::worlds: an episode's world does not change, as in the loop, which keeps it in place).
struct RecordedTick {
    std::size_t world = 0;
    safety::FilterInputs in;
    safety::BarrierMode mode = safety::BarrierMode::Elliptical;
};

/// Every filtered tick of a set of episodes, with the command the loop produced for it.
struct Corpus {
    int m = 0;
    std::vector<safety::World> worlds;  ///< one per episode
    std::vector<RecordedTick> inputs;
    std::vector<Vec2f> recordedU;
    int episodes = 0;
    int goalsReached = 0;
    std::string sources;
};

/// One filter per barrier mode (the episodes alternate elliptical and circular), all with the
/// same parameters otherwise.
class Filters {
public:
    explicit Filters(const safety::FilterParams& params)
        : elliptical_(withMode(params, safety::BarrierMode::Elliptical)),
          circular_(withMode(params, safety::BarrierMode::Circular)) {}
    safety::SafetyFilter& operator()(safety::BarrierMode mode) {
        return mode == safety::BarrierMode::Circular ? circular_ : elliptical_;
    }

private:
    static safety::FilterParams withMode(safety::FilterParams p, safety::BarrierMode mode) {
        p.mode = mode;
        return p;
    }
    safety::SafetyFilter elliptical_;
    safety::SafetyFilter circular_;
};

/// One closed-loop episode: ControlLoop + exact plant (the composition of sim::runTrial, without
/// its metrics), appending each filtered tick's FilterInputs to the corpus.
void recordEpisode(const app::LoopConfig& config, const hal::host::PlantState& start, const std::vector<float>& z,
                   int ticks, Corpus& corpus) {
    hal::host::SimClock clock;
    hal::host::WallClock wall;
    hal::host::SimulatedPlant plant(start, clock, 1, hal::host::Integrator::Exact);
    RecordingTelemetry telemetry;
    app::ControlLoop loop(config, clock, wall, plant, plant, &telemetry);
    const double dtS = static_cast<double>(config.period.us()) * 1e-6;
    bool reached = false;
    bool worldRecorded = false;
    for (int k = 0; k <= ticks; ++k) {
        const float risk = static_cast<std::size_t>(k) < z.size() ? z[static_cast<std::size_t>(k)] : 0.0f;
        const app::TickOutcome outcome = loop.tick(app::RiskSample{risk, false});
        if (outcome == app::TickOutcome::GoalReached) {
            reached = true;
            break;
        }
        if (outcome == app::TickOutcome::Filtered) {
            const hal::TelemetryRecord& r = telemetry.record();
            if (!worldRecorded) {
                corpus.worlds.push_back(loop.filterStage().world());
                worldRecorded = true;
            }
            RecordedTick tick;
            tick.world = corpus.worlds.size() - 1;
            tick.in.state = r.state;
            const int wp = std::min(r.waypointIndex, config.waypoints.size() - 1);
            tick.in.goal = config.waypoints[wp];
            tick.in.risk = r.risk;
            tick.mode = config.filter.mode;
            corpus.inputs.push_back(tick);
            corpus.recordedU.push_back(telemetry.u());
        }
        plant.advance(dtS, [](double, const hal::host::PlantState&, double) {});
        clock.advance(config.period.us());
    }
    ++corpus.episodes;
    corpus.goalsReached += reached ? 1 : 0;
}

/// The loop configuration of an episode: the simulator's mapping for the paper's controller of
/// this barrier mode, with one filter configuration for every episode (paper-s2's controller, the
/// paper's table 1), so the replay can check every recorded command against one filter per mode.
app::LoopConfig episodeConfig(const sim::Scenario& sc, const std::vector<sim::ObstacleSpec>& obstacles,
                              const safety::FilterParams& params, safety::BarrierMode mode) {
    const int controller = sim::findController(mode == safety::BarrierMode::Circular ? "circular" : "elliptical");
    app::LoopConfig config = sim::loopConfig(sc, obstacles, sim::kControllers[static_cast<std::size_t>(controller)]);
    config.filter = params;
    config.filter.mode = mode;
    return config;
}

/// Paper scenario trials (obstacles perturbed per trial as the simulator does), m = 2.
void recordScenarioTrials(const sim::Scenario& sc, const safety::FilterParams& params, int trials,
                          const std::vector<float>& z, Corpus& corpus) {
    for (int t = 0; t < trials; ++t) {
        const auto mode = (t % 2 == 0) ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
        const auto obstacles = sim::perturbObstacles(sc, 1000u + static_cast<std::uint64_t>(t));
        const app::LoopConfig config = episodeConfig(sc, obstacles, params, mode);
        hal::host::PlantState start;
        start.x = sc.startX;
        start.y = sc.startY;
        start.v = sc.startVMps;
        start.theta = sc.startThetaRad;
        recordEpisode(config, start, z, sim::tickBudget(sc), corpus);
    }
}

/// Random obstacle fields with m obstacles (obstacle_field.hpp, shared with the target bench).
void recordFields(const sim::Scenario& sc, const safety::FilterParams& params, int m, int episodes,
                  const std::vector<float>& z, Corpus& corpus) {
    for (int e = 0; e < episodes; ++e) {
        const auto mode = (e % 2 == 0) ? safety::BarrierMode::Elliptical : safety::BarrierMode::Circular;
        app::LoopConfig config = episodeConfig(sc, {}, params, mode);
        earshot::benchfield::Field field;
        earshot::benchfield::makeField(m, static_cast<std::uint32_t>(e), field);
        for (const safety::Obstacle& o : field.obstacles) {
            (void)config.obstacles.push(o);
        }
        config.waypoints.clear();
        (void)config.waypoints.push(field.goal);
        hal::host::PlantState start;
        start.x = static_cast<double>(field.start.x);
        start.y = static_cast<double>(field.start.y);
        start.theta = static_cast<double>(field.start.theta);
        recordEpisode(config, start, z, sim::tickBudget(sc), corpus);
    }
}

/// Replays every recorded input once and counts commands that differ (bitwise) from the loop's.
std::size_t replayMismatches(const Corpus& corpus, const safety::FilterParams& params, int& activeTicks,
                             int& infeasibleTicks) {
    Filters filter(params);
    safety::FilterOutputs out;
    std::size_t bad = 0;
    activeTicks = 0;
    infeasibleTicks = 0;
    for (std::size_t i = 0; i < corpus.inputs.size(); ++i) {
        const RecordedTick& tick = corpus.inputs[i];
        filter(tick.mode).step(corpus.worlds[tick.world], tick.in, out);
        if (std::memcmp(&out.u, &corpus.recordedU[i], sizeof(Vec2f)) != 0) {
            ++bad;
        }
        activeTicks += (out.u.x() != out.uNom.x() || out.u.y() != out.uNom.y()) ? 1 : 0;
        infeasibleTicks += out.status == safety::FilterStatus::Infeasible ? 1 : 0;
    }
    return bad;
}

// ---------------------------------------------------------------------------------------------
// Timing

struct StepRow {
    int m = 0;
    std::size_t distinct = 0;
    int episodes = 0;
    int goalsReached = 0;
    int activeTicks = 0;
    int infeasibleTicks = 0;
    std::size_t mismatches = 0;
    std::string sources;
    bench::Summary ns;
    bench::Summary intrinsic;     ///< per-input minimum over repeated passes
    bench::Summary intrinsicFtz;  ///< the same with FTZ|DAZ (what-if)
    std::size_t subnormal = 0;
    bench::Summary cold;  ///< after evicting the caches before every tick
};

/// Replays the corpus round-robin: each tick copies the next recorded input into the loop's
/// (hot) input struct outside the timed region, as FilterStage fills inputs_, then times one
/// SafetyFilter::step(world, inputs, outputs).
bench::Summary timeSteps(const Corpus& corpus, const safety::FilterParams& params, long ticks, long warmup,
                         const bench::TscTimer& tc, volatile float& sink) {
    Filters filters(params);
    safety::FilterInputs in;
    safety::FilterOutputs out;
    const std::size_t n = corpus.inputs.size();
    std::size_t j = 0;
    for (long i = 0; i < warmup; ++i) {
        const RecordedTick& tick = corpus.inputs[j];
        const safety::World& world = corpus.worlds[tick.world];
        in = tick.in;
        safety::SafetyFilter& filter = filters(tick.mode);
        j = j + 1 == n ? 0 : j + 1;
        filter.step(world, in, out);
        sink = sink + out.u.x();
    }
    std::vector<double> samples(static_cast<std::size_t>(ticks));
    for (long i = 0; i < ticks; ++i) {
        const RecordedTick& tick = corpus.inputs[j];
        const safety::World& world = corpus.worlds[tick.world];
        in = tick.in;
        safety::SafetyFilter& filter = filters(tick.mode);
        j = j + 1 == n ? 0 : j + 1;
        const auto t0 = bench::ticksBegin();
        filter.step(world, in, out);
        const auto t1 = bench::ticksEnd();
        sink = sink + out.u.x();
        samples[static_cast<std::size_t>(i)] = tc.ns(t0, t1);
    }
    return bench::summarise(samples);
}

/// Input-dependent cost with the noise taken out: every distinct input replayed `repeats` times
/// (each a separate pass over the corpus, so the predictor never sees one input twice in a row),
/// keeping each input's fastest time. Interrupts and a busy sibling hyperthread only ever add
/// time, so the per-input minimum is the cost of that input; its distribution shows which tail
/// is the algorithm's and which is the machine's.
bench::Summary timePerInputMinimum(const Corpus& corpus, const safety::FilterParams& params, int repeats,
                                   bool flushSubnormals, const bench::TscTimer& tc, volatile float& sink) {
    // What-if only: FTZ|DAZ changes results for subnormal operands (the firmware does not set it).
    const unsigned savedCsr = _mm_getcsr();
    if (flushSubnormals) _mm_setcsr(savedCsr | 0x8040u);
    Filters filters(params);
    safety::FilterInputs in;
    safety::FilterOutputs out;
    std::vector<double> best(corpus.inputs.size(), 1e300);
    for (int r = 0; r < repeats; ++r) {
        for (std::size_t j = 0; j < corpus.inputs.size(); ++j) {
            const RecordedTick& tick = corpus.inputs[j];
            const safety::World& world = corpus.worlds[tick.world];
            in = tick.in;
            safety::SafetyFilter& filter = filters(tick.mode);
            const auto t0 = bench::ticksBegin();
            filter.step(world, in, out);
            const auto t1 = bench::ticksEnd();
            sink = sink + out.u.x();
            best[j] = std::min(best[j], tc.ns(t0, t1));
        }
    }
    _mm_setcsr(savedCsr);
    return bench::summarise(best);
}

/// A 10 Hz loop never runs hot: between two ticks the detector and everything else run for
/// 100 ms. Before each timed tick this walks a buffer twice the size of this core's L2 (writing
/// one byte per cache line), so the filter's code and data come from L3 or memory, then copies
/// the next input (the loop has just written it, so it is hot) and times the step.
bench::Summary timeColdSteps(const Corpus& corpus, const safety::FilterParams& params, long ticks,
                             std::size_t evictBytes, const bench::TscTimer& tc, volatile float& sink) {
    Filters filters(params);
    safety::FilterInputs in;
    safety::FilterOutputs out;
    std::vector<unsigned char> evict(evictBytes, 1);
    const std::size_t n = corpus.inputs.size();
    const std::size_t stride = n > 7919 ? 7919 : 1;  // spread the cold ticks over the corpus
    std::size_t j = 0;
    std::vector<double> samples(static_cast<std::size_t>(ticks));
    for (long i = 0; i < ticks; ++i) {
        for (std::size_t k = 0; k < evict.size(); k += 64) evict[k] = static_cast<unsigned char>(evict[k] + 1);
        const RecordedTick& tick = corpus.inputs[j];
        const safety::World& world = corpus.worlds[tick.world];
        in = tick.in;
        safety::SafetyFilter& filter = filters(tick.mode);
        j = (j + stride) % n;
        const auto t0 = bench::ticksBegin();
        filter.step(world, in, out);
        const auto t1 = bench::ticksEnd();
        sink = sink + out.u.x();
        samples[static_cast<std::size_t>(i)] = tc.ns(t0, t1);
    }
    sink = sink + static_cast<float>(evict[64]);
    return bench::summarise(samples);
}

/// Inputs with a subnormal state component (a stopped robot's speed decaying through the
/// subnormal range): on x86 every arithmetic operation on them takes a microcode assist.
std::size_t subnormalInputs(const Corpus& corpus) {
    std::size_t n = 0;
    for (const auto& tick : corpus.inputs) {
        const earshot::UnicycleState& st = tick.in.state;
        const float f[4] = {st.x, st.y, st.v, st.theta};
        bool any = false;
        for (float x : f) any = any || std::fpclassify(x) == FP_SUBNORMAL;
        n += any ? 1 : 0;
    }
    return n;
}

struct QpRow {
    int m = 0;
    bench::Summary ns;
    double meanUntimedNs = 0.0;
    int optimal = 0;
};

QpRow timeQp(int m, int instances, int passes, const bench::TscTimer& tc, volatile float& sink) {
    const auto problems = bench::makeQpInstances(m, instances, 0xBE7C4000u + static_cast<unsigned>(m));
    bench::QpSweep sweep = bench::timeQpSolves(problems, passes, tc, sink);
    QpRow row;
    row.m = m;
    row.optimal = sweep.optimal;
    row.meanUntimedNs = sweep.untimedNs / instances;
    row.ns = bench::summarise(sweep.ns);
    return row;
}

struct AudioRow {
    std::string name;
    bench::Summary hopNs;            ///< one hop (hopSamples samples) per timed call
    double nsPerAudioSecond = 0;     ///< median pass over the clip in 256-sample chunks (AudioRisk's)
    double minNsPerAudioSecond = 0;  ///< fastest pass (least disturbed by other load)
    double onFraction = 0;
    int hopSamples = 0;
};

template <class Detector, class Config>
AudioRow timeDetector(const char* name, const Config& cfg, const std::vector<std::int16_t>& x, int rate, int passes,
                      const bench::TscTimer& tc) {
    AudioRow row;
    row.name = name;
    {
        // Per hop: each timed call hands over exactly one hop of samples, so it completes one hop.
        auto sink = [](const audio::HopReport&) {};
        Detector det(cfg);
        const std::size_t hop = static_cast<std::size_t>(det.hopSamples());
        row.hopSamples = det.hopSamples();
        for (std::size_t i = 0; i + hop <= x.size(); i += hop) det.process(x.data() + i, static_cast<int>(hop), sink);
        det.reset();
        std::vector<double> samples;
        samples.reserve(x.size() / hop + 1);
        for (std::size_t i = 0; i + hop <= x.size(); i += hop) {
            const auto t0 = bench::ticksBegin();
            det.process(x.data() + i, static_cast<int>(hop), sink);
            const auto t1 = bench::ticksEnd();
            samples.push_back(tc.ns(t0, t1));
        }
        row.hopNs = bench::summarise(samples);
    }
    constexpr std::size_t kChunk = 256;  // AudioRisk's read size
    const bench::DetectorPasses passesOut = bench::timeDetectorPasses<Detector>(cfg, x, rate, passes, kChunk, tc);
    row.nsPerAudioSecond = passesOut.nsPerAudioSecond;
    row.minNsPerAudioSecond = passesOut.minNsPerAudioSecond;
    row.onFraction = passesOut.onFraction;
    return row;
}

struct Fit {
    double a = 0, b = 0, r2 = 0;  ///< cost = a + b m
    double c2 = 0;                ///< quadratic term of cost = a2 + b2 m + c2 m^2
    double a2 = 0, b2 = 0;
};

/// Least-squares line (and parabola, to show the m^2 term is negligible) through (m, y).
Fit fitGrowth(const std::vector<double>& m, const std::vector<double>& y) {
    Fit f;
    const std::size_t n = m.size();
    if (n < 3) return f;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sx += m[i];
        sy += y[i];
        sxx += m[i] * m[i];
        sxy += m[i] * y[i];
    }
    const double dn = static_cast<double>(n);
    f.b = (dn * sxy - sx * sy) / (dn * sxx - sx * sx);
    f.a = (sy - f.b * sx) / dn;
    const double mean = sy / dn;
    double ssRes = 0, ssTot = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double e = y[i] - (f.a + f.b * m[i]);
        ssRes += e * e;
        ssTot += (y[i] - mean) * (y[i] - mean);
    }
    f.r2 = ssTot > 0 ? 1.0 - ssRes / ssTot : 1.0;
    // Parabola: normal equations of [1 m m^2], solved by Cramer's rule.
    double s[5] = {0, 0, 0, 0, 0}, t[3] = {0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
        double p = 1.0;
        for (int k = 0; k < 5; ++k) {
            s[k] += p;
            if (k < 3) t[k] += p * y[i];
            p *= m[i];
        }
    }
    auto det3 = [](double a11, double a12, double a13, double a21, double a22, double a23, double a31, double a32,
                   double a33) {
        return a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) + a13 * (a21 * a32 - a22 * a31);
    };
    const double d = det3(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    if (d != 0.0) {
        f.a2 = det3(t[0], s[1], s[2], t[1], s[2], s[3], t[2], s[3], s[4]) / d;
        f.b2 = det3(s[0], t[0], s[2], s[1], t[1], s[3], s[2], t[2], s[4]) / d;
        f.c2 = det3(s[0], s[1], t[0], s[1], s[2], t[1], s[2], s[3], t[2]) / d;
    }
    return f;
}

std::string loadAverage() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a.empty() ? "unknown" : a + " " + b + " " + c;
}

std::string kernel() {
    utsname u{};
    return uname(&u) == 0 ? std::string(u.sysname) + " " + u.release : "unknown";
}

std::string buildFlags() {
#if defined(__OPTIMIZE__)
    const char* opt = "optimised";
#else
    const char* opt = "NOT optimised (-O0: figures are meaningless)";
#endif
#if defined(NDEBUG)
    const char* nd = ", NDEBUG";
#else
    const char* nd = "";
#endif
#if defined(__SANITIZE_ADDRESS__)
    const char* san = ", ASan (figures are meaningless)";
#else
    const char* san = "";
#endif
    return std::string("g++ ") + __VERSION__ + ", " + opt + nd + san;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"earshot loop-latency benchmark: the control step over recorded simulator inputs"};
    long ticks = 1000000;
    long warmup = 100000;
    int fieldEpisodes = 40;
    int paperTrials = 20;
    int qpInstances = 20000;
    int qpPasses = 3;
    int audioPasses = 5;
    int simTrials = 100;
    int minRepeats = 7;
    long coldTicks = 5000;
    double audioSeconds = 0.0;
    std::size_t evictKiB = 4096;
    std::string jsonPath;
    std::string scenarioDir = EARSHOT_SCENARIO_DIR;
    std::vector<int> sizes{1, 2, 4, 8, 16};
    app.add_option("--m", sizes, "obstacle counts to measure")->check(CLI::Range(1, safety::kMaxObstacles));
    app.add_option("--ticks", ticks, "timed ticks per m (after the warm-up)")->check(CLI::PositiveNumber);
    app.add_option("--warmup", warmup, "untimed warm-up ticks per m")->check(CLI::NonNegativeNumber);
    app.add_option("--field-episodes", fieldEpisodes, "random-field episodes recorded per m")
        ->check(CLI::PositiveNumber);
    app.add_option("--paper-trials", paperTrials, "paper-s1 and paper-s2 trials each, recorded for m = 2")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--min-repeats", minRepeats, "passes for the per-input minimum cost")->check(CLI::PositiveNumber);
    app.add_option("--cold-ticks", coldTicks, "ticks timed after evicting the caches (0: skip)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--evict-kib", evictKiB, "buffer walked before each cold tick [KiB]")->check(CLI::PositiveNumber);
    app.add_option("--qp-instances", qpInstances, "distinct QP instances per m")->check(CLI::PositiveNumber);
    app.add_option("--qp-passes", qpPasses, "timed passes over the QP instances")->check(CLI::PositiveNumber);
    app.add_option("--audio-passes", audioPasses, "passes over the audio (median reported)")
        ->check(CLI::PositiveNumber);
    app.add_option("--audio-seconds", audioSeconds, "audio benchmarked, from the start of the clip (0: all of it)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--sim-trials", simTrials, "paper-s2 Monte Carlo trials timed for throughput (0: skip)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--scenario-dir", scenarioDir, "directory with paper-s1.toml and paper-s2.toml");
    app.add_option("--json", jsonPath, "also write the figures as JSON to this file (atomically)");
    CLI11_PARSE(app, argc, argv);

    const std::string loadBefore = loadAverage();
    const int core = bench::pinToCore();
    const bench::TscTimer tc = bench::calibrateTsc();

    // Scenarios and the paper-s2 audio risk (rendered and run through the robust detector by
    // the simulator's own code): the z every recorded episode sees, and the audio benchmarked.
    sim::Scenario s1;
    sim::Scenario s2;
    std::string error;
    if (!sim::loadScenario(scenarioDir + "/paper-s1.toml", s1, error) ||
        !sim::loadScenario(scenarioDir + "/paper-s2.toml", s2, error)) {
        std::fprintf(stderr, "loop_bench: %s\n", error.c_str());
        return 2;
    }
    sim::RiskTimeline risk;
    if (!sim::buildRiskTimeline(s2, sim::DetectorKind::Robust, sim::tickBudget(s2), sim::periodUs(s2), "", risk,
                                error)) {
        std::fprintf(stderr, "loop_bench: %s: %s\n", s2.path.c_str(), error.c_str());
        return 2;
    }
    const safety::FilterParams params = sim::filterParams(s2, safety::BarrierMode::Elliptical);

    volatile float sink = 0.0f;
    bool replayOk = true;
    std::vector<StepRow> stepRows;
    const auto recordStart = std::chrono::steady_clock::now();
    for (const int m : sizes) {
        Corpus corpus;
        corpus.m = m;
        std::ostringstream src;
        // The paper scenarios join the corpus of their own obstacle count (2 each).
        for (const sim::Scenario* sc : {&s1, &s2}) {
            if (paperTrials > 0 && static_cast<int>(sc->obstacles.size()) == m) {
                recordScenarioTrials(*sc, params, paperTrials, risk.zAtTick, corpus);
                src << paperTrials << " " << sc->name << " trials + ";
            }
        }
        recordFields(s2, params, m, fieldEpisodes, risk.zAtTick, corpus);
        src << fieldEpisodes << " random fields";
        corpus.sources = src.str();
        StepRow row;
        row.m = m;
        row.distinct = corpus.inputs.size();
        row.episodes = corpus.episodes;
        row.goalsReached = corpus.goalsReached;
        row.sources = corpus.sources;
        if (corpus.inputs.empty()) {
            std::fprintf(stderr, "loop_bench: no filtered ticks recorded for m = %d\n", m);
            return 2;
        }
        row.mismatches = replayMismatches(corpus, params, row.activeTicks, row.infeasibleTicks);
        replayOk = replayOk && row.mismatches == 0;
        row.ns = timeSteps(corpus, params, ticks, warmup, tc, sink);
        row.intrinsic = timePerInputMinimum(corpus, params, minRepeats, false, tc, sink);
        row.intrinsicFtz = timePerInputMinimum(corpus, params, minRepeats, true, tc, sink);
        row.subnormal = subnormalInputs(corpus);
        if (coldTicks > 0) row.cold = timeColdSteps(corpus, params, coldTicks, evictKiB * 1024u, tc, sink);
        stepRows.push_back(row);
    }
    const double recordAndStepS = std::chrono::duration<double>(std::chrono::steady_clock::now() - recordStart).count();

    std::vector<QpRow> qpRows;
    for (const int m : sizes) qpRows.push_back(timeQp(m, qpInstances, qpPasses, tc, sink));

    std::vector<AudioRow> audioRows;
    const int rate = risk.sampleRateHz;
    std::vector<std::int16_t> clip = risk.samples;
    if (audioSeconds > 0.0 && rate > 0) {
        clip.resize(std::min(clip.size(), static_cast<std::size_t>(audioSeconds * rate)));
    }
    const bool haveAudio = !clip.empty() && rate > 0;
    if (haveAudio) {
        bench::forEachDetector(rate, [&](const char* name, auto detector, const auto& cfg) {
            using Detector = typename decltype(detector)::type;
            audioRows.push_back(timeDetector<Detector>(name, cfg, clip, rate, audioPasses, tc));
        });
    }

    // Simulator throughput: the paper-s2 Monte Carlo, all three controllers, one worker thread
    // (this process is pinned to one core); the audio is analysed once, before the clock starts.
    double simSeconds = 0.0;
    long simTicks = 0;
    if (simTrials > 0) {
        sim::StudyOptions options;
        options.trials = simTrials;
        options.seed = 1;
        options.jobs = 1;
        options.controllers = {0, 1, 2};
        sim::StudyResult result;
        const auto t0 = std::chrono::steady_clock::now();
        if (!sim::runStudy(s2, risk, options, result, error)) {
            std::fprintf(stderr, "loop_bench: %s\n", error.c_str());
            return 2;
        }
        simSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (const auto& c : result.controllers)
            for (const auto& t : c.trials) simTicks += t.ticks;
    }
    const std::string loadAfter = loadAverage();

    // Growth fit of the median step cost.
    std::vector<double> fm, fy, fyIntrinsic;
    for (const auto& r : stepRows) {
        fm.push_back(r.m);
        fy.push_back(r.ns.median);
        fyIntrinsic.push_back(r.intrinsic.median);
    }
    const Fit fit = fitGrowth(fm, fy);
    const Fit fitIntrinsic = fitGrowth(fm, fyIntrinsic);

    // ------------------------------------------------------------------------------ Markdown
    std::ostringstream md;
    char buf[512];
    md << "# Loop latency (loop_bench)\n\n";
    md << "Machine: " << bench::machineDescription() << "; " << kernel() << "; pinned to core " << core << "; TSC "
       << (tc.ticksPerNs) << " GHz; timer overhead " << tc.overheadTicks << " ticks subtracted; " << buildFlags()
       << ".\n";
    md << "Load average (1/5/15 min): " << loadBefore << " at start, " << loadAfter << " at end.\n\n";
    md << "## Control step: SafetyFilter::step(world, inputs, outputs) over recorded inputs\n\n";
    md << "Inputs recorded from closed-loop episodes (ControlLoop + exact-flow plant, paper-s2 audio risk "
          "from the robust detector; elliptical and circular barriers alternate), replayed round-robin; "
       << ticks << " timed ticks per m after " << warmup << " warm-up ticks, each timed alone.\n\n";
    md << "| m | min ns | median ns | p99 ns | p99.9 ns | max ns | mean ns | distinct inputs | episodes (goal reached) "
          "| "
          "filter active | infeasible | replay mismatches |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : stepRows) {
        std::snprintf(
            buf, sizeof buf, "| %d | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %zu | %d (%d) | %.1f%% | %d | %zu |\n",
            r.m, r.ns.min, r.ns.median, r.ns.p99, r.ns.p999, r.ns.max, r.ns.mean, r.distinct, r.episodes,
            r.goalsReached, 100.0 * r.activeTicks / static_cast<double>(r.distinct), r.infeasibleTicks, r.mismatches);
        md << buf;
    }
    md << "\nInput-dependent cost (each distinct input's fastest of " << minRepeats
       << " passes: machine noise removed, the spread that remains is the algorithm's):\n\n";
    md << "| m | inputs | min ns | median ns | p99 ns | p99.9 ns | max ns | inputs with a subnormal state | "
          "what-if FTZ/DAZ: median / p99.9 / max ns |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : stepRows) {
        std::snprintf(
            buf, sizeof buf, "| %d | %zu | %.0f | %.0f | %.0f | %.0f | %.0f | %zu (%.2f%%) | %.0f / %.0f / %.0f |\n",
            r.m, r.intrinsic.count, r.intrinsic.min, r.intrinsic.median, r.intrinsic.p99, r.intrinsic.p999,
            r.intrinsic.max, r.subnormal, 100.0 * static_cast<double>(r.subnormal) / static_cast<double>(r.distinct),
            r.intrinsicFtz.median, r.intrinsicFtz.p999, r.intrinsicFtz.max);
        md << buf;
    }
    if (coldTicks > 0) {
        md << "\nCold caches (a " << evictKiB << " KiB buffer walked before each of " << coldTicks
           << " ticks, as the other 100 ms of a 10 Hz loop would):\n\n";
        md << "| m | min ns | median ns | p99 ns | p99.9 ns | max ns |\n|---|---|---|---|---|---|\n";
        for (const auto& r : stepRows) {
            std::snprintf(buf, sizeof buf, "| %d | %.0f | %.0f | %.0f | %.0f | %.0f |\n", r.m, r.cold.min,
                          r.cold.median, r.cold.p99, r.cold.p999, r.cold.max);
            md << buf;
        }
    }
    md << "\nSources per m: ";
    for (const auto& r : stepRows) md << "m=" << r.m << ": " << r.sources << "; ";
    std::snprintf(buf, sizeof buf,
                  "\n\nGrowth of the median: cost = %.1f + %.1f m ns, R^2 = %.4f (least squares over m = 1..16); "
                  "quadratic fit: %.1f + %.1f m + %.3f m^2 ns.\n\n",
                  fit.a, fit.b, fit.r2, fit.a2, fit.b2, fit.c2);
    md << buf;
    std::snprintf(buf, sizeof buf,
                  "Growth of the per-input-minimum median (noise removed): cost = %.1f + %.1f m ns, R^2 = %.4f; "
                  "quadratic fit: %.1f + %.1f m + %.3f m^2 ns.\n\n",
                  fitIntrinsic.a, fitIntrinsic.b, fitIntrinsic.r2, fitIntrinsic.a2, fitIntrinsic.b2, fitIntrinsic.c2);
    md << buf;
    md << "Marginal cost per added obstacle (per-input-minimum median; flat or falling = at most linear): ";
    for (std::size_t i = 1; i < stepRows.size(); ++i) {
        const auto& lo = stepRows[i - 1];
        const auto& hi = stepRows[i];
        std::snprintf(buf, sizeof buf, "%sm %d->%d: %.1f ns", i > 1 ? "; " : "", lo.m, hi.m,
                      (hi.intrinsic.median - lo.intrinsic.median) / static_cast<double>(hi.m - lo.m));
        md << buf;
    }
    md << ".\n\n";

    md << "## QP alone (qp::solve, float) over distinct random feasible instances\n\n";
    md << qpInstances << " distinct instances per m, " << qpPasses << " timed passes.\n\n";
    md << "| m | min ns | median ns | p99 ns | p99.9 ns | max ns | mean ns (untimed sweep) | optimal "
          "|\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : qpRows) {
        std::snprintf(buf, sizeof buf, "| %d | %.0f | %.0f | %.0f | %.0f | %.0f | %.1f | %d/%zu |\n", r.m, r.ns.min,
                      r.ns.median, r.ns.p99, r.ns.p999, r.ns.max, r.meanUntimedNs, r.optimal, r.ns.count);
        md << buf;
    }

    double robustNsPerS = 0.0;
    md << "\n## Audio detectors (paper-s2 audio, " << rate << " Hz, "
       << (haveAudio ? static_cast<double>(clip.size()) / rate : 0.0) << " s, int16)\n\n";
    if (haveAudio) {
        md << "| detector | hop samples | hop min ns | hop median ns | hop p99 ns | hop p99.9 ns | hop max ns | "
              "ns per audio second, median pass (256-sample chunks) | fastest pass | x real time (median) | ON "
              "fraction |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (const auto& r : audioRows) {
            std::snprintf(
                buf, sizeof buf, "| %s | %d | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.3f |\n",
                r.name.c_str(), r.hopSamples, r.hopNs.min, r.hopNs.median, r.hopNs.p99, r.hopNs.p999, r.hopNs.max,
                r.nsPerAudioSecond, r.minNsPerAudioSecond, 1e9 / r.nsPerAudioSecond, r.onFraction);
            md << buf;
            if (r.name == "robust") robustNsPerS = r.nsPerAudioSecond;  // median pass: the conservative one
        }
    } else {
        md << "(no audio in the scenario)\n";
    }

    md << "\n## CPU share: 10 Hz control + 16 kHz robust detector, one core\n\n";
    md << "share = (10 x step + robust detector ns per audio second) / 1e9 ns.\n\n";
    md << "| m | share at median step | share at p99.9 step |\n|---|---|---|\n";
    std::vector<double> shareMedian, shareTail;
    for (const auto& r : stepRows) {
        const double a = (10.0 * r.ns.median + robustNsPerS) / 1e9;
        const double b = (10.0 * r.ns.p999 + robustNsPerS) / 1e9;
        shareMedian.push_back(a);
        shareTail.push_back(b);
        std::snprintf(buf, sizeof buf, "| %d | %.5f%% | %.5f%% |\n", r.m, 100.0 * a, 100.0 * b);
        md << buf;
    }

    const int controllers = 3;
    if (simTrials > 0) {
        md << "\n## Simulator throughput (paper-s2 Monte Carlo, 3 controllers, 1 worker thread)\n\n";
        std::snprintf(buf, sizeof buf,
                      "%d trials x %d controllers = %d episodes, %ld control ticks in %.3f s: %.1f trials/s, "
                      "%.1f episodes/s, %.0f ticks/s (audio analysed once before timing).\n",
                      simTrials, controllers, simTrials * controllers, simTicks, simSeconds, simTrials / simSeconds,
                      simTrials * controllers / simSeconds, static_cast<double>(simTicks) / simSeconds);
        md << buf;
    }
    md << "\nTargets: m=2 median <= 300 ns and p99.9 <= 2000 ns; m=16 median <= 2000 ns; growth at "
          "most linear.\n";
    if (!replayOk) md << "\nERROR: the replay did not reproduce the recorded commands bit for bit.\n";
    std::fputs(md.str().c_str(), stdout);
    std::fprintf(stderr, "loop_bench: recording + step timing took %.1f s\n", recordAndStepS);

    if (!jsonPath.empty()) {
        using bench::Json;
        using bench::summaryJson;
        Json js;
        js["benchmark"] = "loop";
        js["machine"] = bench::machineDescription();
        js["kernel"] = kernel();
        js["build"] = buildFlags();
        js["core"] = core;
        js["tsc_ghz"] = tc.ticksPerNs;
        js["timer_overhead_ticks"] = tc.overheadTicks;
        js["load_before"] = loadBefore;
        js["load_after"] = loadAfter;
        js["ticks"] = ticks;
        js["warmup"] = warmup;
        Json& step = js["step"] = Json::array();
        for (std::size_t i = 0; i < stepRows.size(); ++i) {
            const auto& r = stepRows[i];
            step.push_back({{"m", r.m},
                            {"distinct_inputs", r.distinct},
                            {"episodes", r.episodes},
                            {"goals_reached", r.goalsReached},
                            {"active_ticks", r.activeTicks},
                            {"infeasible_ticks", r.infeasibleTicks},
                            {"replay_mismatches", r.mismatches},
                            {"sources", r.sources},
                            {"ns", summaryJson(r.ns)},
                            {"per_input_min_ns", summaryJson(r.intrinsic)},
                            {"per_input_min_ftz_daz_ns", summaryJson(r.intrinsicFtz)},
                            {"cold_ns", summaryJson(r.cold)},
                            {"subnormal_inputs", r.subnormal},
                            {"cpu_share_median", shareMedian[i]},
                            {"cpu_share_p999", shareTail[i]}});
        }
        const auto fitJson = [](const Fit& f) {
            return Json{{"a_ns", f.a},    {"b_ns_per_obstacle", f.b}, {"r2", f.r2},
                        {"quad_a", f.a2}, {"quad_b", f.b2},           {"quad_c", f.c2}};
        };
        js["step_fit"] = fitJson(fit);
        js["step_fit_per_input_min"] = fitJson(fitIntrinsic);
        Json& qpJson = js["qp"] = Json::array();
        for (const auto& r : qpRows) {
            qpJson.push_back({{"m", r.m},
                              {"instances", qpInstances},
                              {"mean_untimed_ns", r.meanUntimedNs},
                              {"optimal", r.optimal},
                              {"ns", summaryJson(r.ns)}});
        }
        Json detectors = Json::array();
        for (const auto& r : audioRows) {
            detectors.push_back({{"name", r.name},
                                 {"hop_samples", r.hopSamples},
                                 {"ns_per_audio_second", r.nsPerAudioSecond},
                                 {"min_ns_per_audio_second", r.minNsPerAudioSecond},
                                 {"on_fraction", r.onFraction},
                                 {"hop_ns", summaryJson(r.hopNs)}});
        }
        js["audio"] = Json{{"sample_rate_hz", rate},
                           {"seconds", haveAudio ? static_cast<double>(clip.size()) / rate : 0.0},
                           {"detectors", std::move(detectors)}};
        js["sim"] = Json{{"trials", simTrials},
                         {"controllers", controllers},
                         {"seconds", simSeconds},
                         {"ticks", simTicks},
                         {"trials_per_second", simSeconds > 0 ? simTrials / simSeconds : 0.0}};
        if (!hal::host::writeFileAtomic(jsonPath, bench::jsonText(js), error)) {
            std::fprintf(stderr, "loop_bench: %s\n", error.c_str());
            return 2;
        }
    }
    if (sink == 12345.0f) std::fputs("\n", stdout);  // keeps the timed work observable
    return replayOk ? 0 : 1;
}
