// SPDX-License-Identifier: MIT
// The bearing Monte Carlo: a trial's draw, its rendering and scoring, the summary, the reports.
#include "sim/bearing_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>

#include "earshot/audio/bearing_estimator.hpp"
#include "earshot/audio/limits.hpp"
#include "sim/complex_fft.hpp"
#include "sim/fractional_delay.hpp"
#include "sim/generator_synth.hpp"
#include "sim/jackhammer_synth.hpp"
#include "sim/json.hpp"
#include "sim/multichannel_render.hpp"
#include "sim/parallel.hpp"
#include "sim/rng.hpp"

namespace sim {

namespace {

namespace audio = earshot::audio;

constexpr double kDeg = 180.0 / M_PI;

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }  // [-pi, pi]

double angleErrorDeg(double a, double b) { return std::fabs(wrap(a - b)) * kDeg; }

audio::BearingConfig estimatorConfig(const BearingStudyOptions& o) {
    audio::BearingConfig cfg;
    cfg.sampleRateHz = o.sampleRateHz;
    cfg.micCount = o.mics;
    const std::vector<Vec2> mics = arrayLayout(o.mics, o.spacingM);
    for (std::size_t i = 0; i < mics.size() && i < cfg.mics.size(); ++i) {
        cfg.mics[i] = {static_cast<float>(mics[i].x), static_cast<float>(mics[i].y)};
    }
    return cfg;
}

/// A signal covering the source's lead and the trial: the lead must hold the longest path.
std::size_t leadFor(const PointSource& source, const SiteAcoustics& acoustics, const Pose& start, double radiusM,
                    int rateHz) {
    const double longest = longestPathM(source, acoustics, start, radiusM);
    return static_cast<std::size_t>(std::ceil(longest * rateHz / acoustics.speedOfSoundMps)) +
           FractionalDelay::kHalfTaps + 8;
}

void normalise(std::vector<double>& x) {
    double sum = 0.0;
    for (const double v : x) {
        sum += v * v;
    }
    const double rms = x.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(x.size()));
    if (rms > 0.0) {
        for (double& v : x) {
            v /= rms;
        }
    }
}

/// Target over noise power in [lowHz, highHz] on channel 0.
double bandSnrDb(const SiteRender& r, int rateHz, double lowHz, double highHz) {
    const std::size_t n = r.target[0].size();
    std::size_t size = 2;
    while (size < n) {
        size *= 2;
    }
    const ComplexFft& fft = ComplexFft::shared(size);
    std::vector<std::complex<double>> z(size);
    for (std::size_t i = 0; i < n; ++i) {
        z[i] = {r.target[0][i], r.noise[0][i]};
    }
    fft.forward(z);
    double target = 0.0;
    double noise = 0.0;
    for (std::size_t k = 1; k < size / 2; ++k) {
        const double f = static_cast<double>(k) * rateHz / static_cast<double>(size);
        if (f < lowHz || f > highHz) {
            continue;
        }
        const std::complex<double> a = z[k];
        const std::complex<double> b = std::conj(z[size - k]);
        target += std::norm(0.5 * (a + b));
        noise += std::norm(0.5 * (a - b));
    }
    return noise > 0.0 ? 10.0 * std::log10(target / noise) : 0.0;
}

json::Json statsJson(const ErrorStats& s) {
    return json::Json{{"count", s.count},
                      {"median_deg", json::number(s.medianDeg)},
                      {"p90_deg", json::number(s.p90Deg)},
                      {"max_deg", json::number(s.maxDeg)}};
}

const char* layoutName(int mics) { return mics == 4 ? "square" : (mics == 3 ? "triangle" : "pair"); }

}  // namespace

std::vector<Vec2> arrayLayout(int mics, double spacingM) {
    const double h = 0.5 * spacingM;
    if (mics == 4) {
        return {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
    }
    if (mics == 3) {
        const double r = spacingM / std::sqrt(3.0);  // circumradius
        std::vector<Vec2> v;
        for (int i = 0; i < 3; ++i) {
            const double a = 2.0 * M_PI * i / 3.0;
            v.push_back({r * std::cos(a), r * std::sin(a)});
        }
        return v;
    }
    return {{0.0, h}, {0.0, -h}};
}

std::string checkBearingOptions(const BearingStudyOptions& o) {
    auto finiteIn = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    if (o.trials < 1 || o.trials > 1000000) {
        return "--trials must be 1..1000000";
    }
    if (o.mics < 2 || o.mics > 4) {
        return "--mics must be 2, 3 or 4";
    }
    if (o.sampleRateHz < audio::kMinSampleRateHz || o.sampleRateHz > audio::kMaxSampleRateHz) {
        return "--rate must be " + std::to_string(audio::kMinSampleRateHz) + ".." +
               std::to_string(audio::kMaxSampleRateHz) + " Hz";
    }
    if (!finiteIn(o.spacingM, 0.01, 2.0)) {
        return "--spacing-m must be 0.01..2 m";
    }
    if (!finiteIn(o.snrMinDb, -30.0, 60.0) || !finiteIn(o.snrMaxDb, -30.0, 60.0)) {
        return "--snr-min and --snr-max must be -30..60 dB";
    }
    if (o.snrMinDb > o.snrMaxDb) {
        return "--snr-min must not exceed --snr-max";
    }
    if (!finiteIn(o.seconds, 0.25, 60.0)) {
        return "--seconds must be 0.25..60";
    }
    if (!finiteIn(o.distanceMinM, 1.0, 500.0) || !finiteIn(o.distanceMaxM, 1.0, 500.0) ||
        o.distanceMinM > o.distanceMaxM) {
        return "--distance-min and --distance-max must be 1..500 m, min <= max";
    }
    if (!finiteIn(o.maxSpeedMps, 0.0, 5.0)) {
        return "--max-speed must be 0..5 m/s";
    }
    if (!finiteIn(o.maxYawRateRadps, 0.0, 3.0)) {
        return "--max-yaw-rate must be 0..3 rad/s";
    }
    if (!finiteIn(o.generatorShare, 0.0, 0.95)) {
        return "--generator-share must be 0..0.95";
    }
    if (o.jobs < 0) {
        return "--jobs must be 0 (all cores) or more";
    }
    const audio::BearingEstimator probe(estimatorConfig(o));
    if (!probe.usable() || !probe.valid()) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "--spacing-m %g: the estimator cannot use this array at %d Hz (every pair must be 5 mm to %d "
                      "samples of travel apart)",
                      o.spacingM, o.sampleRateHz, audio::kMaxLagSamples - 1);
        return buf;
    }
    return "";
}

ErrorStats errorStats(std::vector<double> e) {
    ErrorStats s;
    s.count = static_cast<int>(e.size());
    if (e.empty()) {
        return s;
    }
    std::sort(e.begin(), e.end());
    const std::size_t n = e.size();
    s.medianDeg = n % 2 == 1 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
    const auto rank = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n)));
    s.p90Deg = e[std::max<std::size_t>(rank, 1) - 1];
    s.maxDeg = e.back();
    return s;
}

BearingSummary summarise(const std::vector<BearingTrial>& trials) {
    BearingSummary s;
    s.trials = static_cast<int>(trials.size());
    std::vector<double> all;
    std::vector<double> confident;
    std::vector<double> best;
    std::vector<double> bestConfident;
    for (const BearingTrial& t : trials) {
        s.invalid += t.valid ? 0 : 1;
        s.ambiguous = s.ambiguous || t.ambiguous;
        s.mirrorNearer += t.mirrorNearer ? 1 : 0;
        all.push_back(t.errorDeg);
        best.push_back(t.bestErrorDeg);
        if (t.confidence > kConfidentAbove) {
            confident.push_back(t.errorDeg);
            bestConfident.push_back(t.bestErrorDeg);
        }
    }
    s.all = errorStats(all);
    s.confident = errorStats(confident);
    s.best = errorStats(best);
    s.bestConfident = errorStats(bestConfident);
    s.confidentFraction =
        trials.empty() ? 0.0 : static_cast<double>(confident.size()) / static_cast<double>(trials.size());
    return s;
}

BearingTrial runBearingTrial(const BearingStudyOptions& o, int trial) {
    BearingTrial r;
    r.trial = trial;
    r.seed = trialSeed(o.seed, static_cast<std::uint64_t>(trial));
    Rng rng(r.seed);
    const int rate = o.sampleRateHz;
    const std::size_t samples = static_cast<std::size_t>(std::lround(o.seconds * rate));

    // The draw: every value is drawn whatever the options, so that one option does not
    // change the others' draws.
    SiteScene scene;
    scene.sampleRateHz = rate;
    scene.samples = samples;
    scene.mics = arrayLayout(o.mics, o.spacingM);
    scene.robot.start = {rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0), rng.uniform(-M_PI, M_PI)};
    scene.robot.speedMps = rng.uniform(0.0, o.maxSpeedMps);
    scene.robot.yawRateRadps = rng.uniform(-o.maxYawRateRadps, o.maxYawRateRadps);
    const Vec2 start{scene.robot.start.xM, scene.robot.start.yM};
    const double distance = rng.uniform(o.distanceMinM, o.distanceMaxM);
    const double azimuth = rng.uniform(-M_PI, M_PI);
    scene.target.positionM = {start.x + distance * std::cos(azimuth), start.y + distance * std::sin(azimuth)};
    scene.target.heightM = rng.uniform(0.2, 1.2);  // the chisel to the exhaust
    SiteAcoustics& ac = scene.acoustics;
    ac.micHeightM = rng.uniform(0.3, 1.0);
    ac.groundReflection = rng.uniform(0.5, 0.95);  // soil to concrete
    ac.rt60S = rng.uniform(0.3, 1.0);
    ac.criticalDistanceM = rng.uniform(8.0, 25.0);
    ac.tailStartS = rng.uniform(0.005, 0.02);
    // The robot stays within `reach` of its start: walls beyond both it and the sources.
    const double reach = o.maxSpeedMps * o.seconds + o.spacingM;
    const int walls = static_cast<int>(3.0 * rng.uniform01());
    Vec2 generatorAt;
    {
        const double d = rng.uniform(3.0, 30.0);
        const double a = rng.uniform(-M_PI, M_PI);
        generatorAt = {start.x + d * std::cos(a), start.y + d * std::sin(a)};
    }
    const double generatorHeight = rng.uniform(0.5, 1.0);
    const double firingHz = rng.uniform(25.0, 50.0);
    for (int w = 0; w < 2; ++w) {
        const double a = rng.uniform(-M_PI, M_PI);
        const Vec2 n{std::cos(a), std::sin(a)};
        auto along = [n](Vec2 p) { return n.x * p.x + n.y * p.y; };
        // The generator counts even when it is off, so the walls do not depend on the option.
        const double beyond = std::max({along(scene.target.positionM), along(start) + reach, along(generatorAt)});
        const double gap = rng.uniform(2.0, 20.0);
        const double reflection = rng.uniform(0.3, 0.8);
        if (w < walls) {
            ac.walls.push_back({n, beyond + gap, reflection});
        }
    }
    r.walls = walls;
    scene.snrDb = rng.uniform(o.snrMinDb, o.snrMaxDb);
    const double blowRateHz = rng.uniform(15.0, 33.0);
    const std::uint64_t sourceSeed = rng.next();
    const std::uint64_t generatorSeed = rng.next();
    const double recordingOffset = rng.uniform01();
    scene.seed = rng.next();

    // The source signals, long enough for their longest path.
    scene.target.leadSamples = leadFor(scene.target, ac, scene.robot.start, reach, rate);
    const std::size_t length = scene.target.leadSamples + samples + FractionalDelay::kHalfTaps + 8;
    if (o.sourceSignal.empty()) {
        scene.target.signal =
            jackhammerBlows(rate, 0.0, static_cast<double>(length + 1) / rate, blowRateHz, sourceSeed);
    } else {
        const std::size_t size = o.sourceSignal.size();
        const auto first = static_cast<std::size_t>(recordingOffset * static_cast<double>(size));
        scene.target.signal.resize(length);
        for (std::size_t j = 0; j < length; ++j) {
            scene.target.signal[j] = o.sourceSignal[(first + j) % size];
        }
    }
    scene.target.signal.resize(length, 0.0);
    normalise(scene.target.signal);
    if (o.generatorShare > 0.0) {
        PointSource g;
        g.positionM = generatorAt;
        g.heightM = generatorHeight;
        g.leadSamples = leadFor(g, ac, scene.robot.start, reach, rate);
        g.signal =
            generatorSound(rate, g.leadSamples + samples + FractionalDelay::kHalfTaps + 8, firingHz, generatorSeed);
        scene.noise.interferers.push_back(std::move(g));
        scene.noise.interfererShare = o.generatorShare;
    }

    const SiteRender render = renderSite(scene);
    r.snrDb = render.snrDb;
    r.directToReverberantDb = render.directToReverberantDb;

    // The microphone port: int16, saturating.
    std::vector<std::int16_t> pcm(render.interleaved.size());
    for (std::size_t i = 0; i < pcm.size(); ++i) {
        const long q = std::lround(static_cast<double>(render.interleaved[i]) * 32768.0);
        r.clippedSamples += (q > 32767 || q < -32768) ? 1 : 0;
        pcm[i] = static_cast<std::int16_t>(std::clamp(q, -32768L, 32767L));
    }
    audio::BearingEstimator estimator(estimatorConfig(o));
    const int frame = rate / 100;
    const int frames = static_cast<int>(samples);
    for (int i = 0; i < frames; i += frame) {
        estimator.process(pcm.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(o.mics),
                          std::min(frame, frames - i), o.mics);
    }
    const audio::SpectralBand band = estimator.band();
    r.bandSnrDb = bandSnrDb(render, rate, band.firstBin * static_cast<double>(rate) / band.fftSize,
                            band.lastBin * static_cast<double>(rate) / band.fftSize);

    // The truth at the end: from the array centre, robot frame.
    const Pose end = poseAt(scene.robot, o.seconds);
    Vec2 centroid;
    for (const Vec2& m : scene.mics) {
        centroid.x += m.x / static_cast<double>(scene.mics.size());
        centroid.y += m.y / static_cast<double>(scene.mics.size());
    }
    const Vec2 centre = toWorld(end, centroid);
    const double dx = scene.target.positionM.x - centre.x;
    const double dy = scene.target.positionM.y - centre.y;
    r.distanceM = std::hypot(dx, dy);
    r.trueBearingRad = wrap(std::atan2(dy, dx) - end.thetaRad);
    if (o.generatorShare > 0.0) {
        r.generatorBearingRad = wrap(std::atan2(generatorAt.y - centre.y, generatorAt.x - centre.x) - end.thetaRad);
    }
    r.speedMps = scene.robot.speedMps;
    r.yawRateRadps = scene.robot.yawRateRadps;

    const audio::BearingEstimate& e = estimator.estimate();
    r.valid = e.valid;
    r.ambiguous = e.ambiguous;
    r.bearingRad = static_cast<double>(e.bearingRad);
    r.mirrorBearingRad = static_cast<double>(e.mirrorBearingRad);
    r.confidence = static_cast<double>(e.confidence);
    r.updates = e.updates;
    if (e.valid) {
        r.errorDeg = angleErrorDeg(r.bearingRad, r.trueBearingRad);
        r.bestErrorDeg = r.errorDeg;
        if (e.ambiguous) {
            const double mirror = angleErrorDeg(r.mirrorBearingRad, r.trueBearingRad);
            r.mirrorNearer = mirror < r.errorDeg;
            r.bestErrorDeg = std::min(mirror, r.errorDeg);
        }
    }
    return r;
}

bool runBearingStudy(const BearingStudyOptions& options, BearingStudyResult& out, std::string& error) {
    error = checkBearingOptions(options);
    if (!error.empty()) {
        return false;
    }
    const auto t0 = std::chrono::steady_clock::now();
    out = BearingStudyResult{};
    out.options = options;
    out.trials.resize(static_cast<std::size_t>(options.trials));
    runIndexed(out.trials.size(), options.jobs,
               [&](std::size_t i) { out.trials[i] = runBearingTrial(options, static_cast<int>(i)); });
    out.summary = summarise(out.trials);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return true;
}

std::string bearingJson(const BearingStudyResult& result) {
    using json::Json;
    const BearingStudyOptions& o = result.options;
    const BearingSummary& s = result.summary;
    Json doc;
    Json& settings = doc["settings"];
    settings["trials"] = o.trials;
    settings["mics"] = o.mics;
    settings["layout"] = layoutName(o.mics);
    settings["spacing_m"] = o.spacingM;
    Json& positions = settings["mic_positions_m"] = Json::array();
    for (const Vec2& m : arrayLayout(o.mics, o.spacingM)) {
        positions.push_back(Json::array({m.x, m.y}));
    }
    settings["rate_hz"] = o.sampleRateHz;
    settings["snr_db"] = Json::array({o.snrMinDb, o.snrMaxDb});
    settings["seconds"] = o.seconds;
    settings["seed"] = o.seed;
    settings["distance_m"] = Json::array({o.distanceMinM, o.distanceMaxM});
    settings["max_speed_mps"] = o.maxSpeedMps;
    settings["max_yaw_rate_radps"] = o.maxYawRateRadps;
    settings["generator_share"] = o.generatorShare;
    settings["source"] = o.sourceSignal.empty() ? "synthetic jackhammer" : o.sourceName;
    settings["confident_above"] = kConfidentAbove;
    Json& summary = doc["summary"];
    summary["trials"] = s.trials;
    summary["invalid"] = s.invalid;
    summary["ambiguous"] = s.ambiguous;
    summary["error"] = statsJson(s.all);
    summary["confident_fraction"] = s.confidentFraction;
    summary["confident_error"] = statsJson(s.confident);
    if (s.ambiguous) {
        summary["nearer_of_mirror_error"] = statsJson(s.best);
        summary["nearer_of_mirror_confident_error"] = statsJson(s.bestConfident);
        summary["mirror_nearer"] = s.mirrorNearer;
    }
    summary["seconds"] = result.seconds;
    Json& trials = doc["trials"] = Json::array();
    for (const BearingTrial& t : result.trials) {
        trials.push_back(Json{{"trial", t.trial},
                              {"seed", t.seed},
                              {"distance_m", t.distanceM},
                              {"true_bearing_rad", t.trueBearingRad},
                              {"snr_db", json::number(t.snrDb)},
                              {"band_snr_db", json::number(t.bandSnrDb)},
                              {"drr_db", json::number(t.directToReverberantDb)},
                              {"walls", t.walls},
                              {"speed_mps", t.speedMps},
                              {"yaw_rate_radps", t.yawRateRadps},
                              {"clipped_samples", t.clippedSamples},
                              {"generator_bearing_rad", json::number(t.generatorBearingRad)},
                              {"valid", t.valid},
                              {"bearing_rad", t.bearingRad},
                              {"mirror_bearing_rad", t.mirrorBearingRad},
                              {"ambiguous", t.ambiguous},
                              {"confidence", t.confidence},
                              {"updates", t.updates},
                              {"error_deg", t.errorDeg},
                              {"nearer_error_deg", t.bestErrorDeg},
                              {"mirror_nearer", t.mirrorNearer}});
    }
    return json::text(doc);
}

std::string bearingReport(const BearingStudyResult& result) {
    const BearingStudyOptions& o = result.options;
    const BearingSummary& s = result.summary;
    std::string text;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "earshot-sim bearing: %d trials, %d mics (%s, %.3f m), %d Hz, SNR %g..%g dB, %g s per trial, "
                  "source %g..%g m, seed %llu\n",
                  s.trials, o.mics, layoutName(o.mics), o.spacingM, o.sampleRateHz, o.snrMinDb, o.snrMaxDb, o.seconds,
                  o.distanceMinM, o.distanceMaxM, static_cast<unsigned long long>(o.seed));
    text += buf;
    if (o.maxSpeedMps > 0.0 || o.maxYawRateRadps > 0.0 || o.generatorShare > 0.0 || !o.sourceSignal.empty()) {
        std::snprintf(buf, sizeof buf,
                      "  robot speed <= %g m/s, turn rate <= %g rad/s, generator share %g, source %s\n", o.maxSpeedMps,
                      o.maxYawRateRadps, o.generatorShare,
                      o.sourceSignal.empty() ? "synthetic jackhammer" : o.sourceName.c_str());
        text += buf;
    }
    text += "bearing error [deg]                      median      p90      max  trials\n";
    auto row = [&](const char* name, const ErrorStats& e, const std::string& note) {
        std::snprintf(buf, sizeof buf, "  %-36s %8.2f %8.2f %8.2f  %d%s\n", name, e.medianDeg, e.p90Deg, e.maxDeg,
                      e.count, note.c_str());
        text += buf;
    };
    char share[48];
    std::snprintf(share, sizeof share, " (%.1f %%)", 100.0 * s.confidentFraction);
    row(s.ambiguous ? "reported bearing, all" : "all", s.all, "");
    row(s.ambiguous ? "reported bearing, confidence > 0.5" : "confidence > 0.5", s.confident, share);
    if (s.ambiguous) {
        row("nearer of bearing and mirror, all", s.best, "");
        row("nearer of bearing and mirror, conf > 0.5", s.bestConfident, "");
        std::snprintf(buf, sizeof buf, "  ambiguous array (front/back): the mirror was the nearer in %d of %d trials\n",
                      s.mirrorNearer, s.trials);
        text += buf;
    }
    std::snprintf(buf, sizeof buf, "  no valid estimate at the end: %d trials (scored 180 deg)\n", s.invalid);
    text += buf;
    return text;
}

}  // namespace sim
