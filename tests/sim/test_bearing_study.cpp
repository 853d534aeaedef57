// SPDX-License-Identifier: MIT
// The bearing Monte Carlo (earshot-sim bearing's library): a small study of the 4-microphone
// square within error bounds, the 2-microphone pair's front/back mirror, independence from the
// thread count, the summary statistics, and the option checks.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/bearing_study.hpp"

TEST_CASE("bearing study: 50 rendered trials of the 10 cm square at 0-10 dB, median and p90 within bounds") {
    sim::BearingStudyOptions o;
    o.trials = 50;
    o.seconds = 1.0;
    o.jobs = 2;
    sim::BearingStudyResult r;
    std::string error;
    REQUIRE(sim::runBearingStudy(o, r, error));
    const sim::BearingSummary& s = r.summary;
    MESSAGE("4 mics, 50 trials of 1 s: median " << s.all.medianDeg << " deg, p90 " << s.all.p90Deg << " deg, max "
                                                << s.all.maxDeg << " deg, confident " << s.confidentFraction);
    CHECK(s.invalid == 0);
    CHECK_FALSE(s.ambiguous);
    CHECK(s.all.medianDeg < 2.0);
    CHECK(s.all.p90Deg < 6.0);
    CHECK(s.confidentFraction > 0.8);
    for (const sim::BearingTrial& t : r.trials) {
        CHECK(t.snrDb >= -0.01);
        CHECK(t.snrDb <= 10.01);
        CHECK(t.distanceM >= 2.9);
        CHECK(t.distanceM <= 30.1);
        CHECK(t.clippedSamples == 0);
        CHECK(t.bestErrorDeg == t.errorDeg);
    }
}

TEST_CASE("bearing study: a 2-mic pair is ambiguous front/back, the nearer of bearing and mirror is accurate") {
    sim::BearingStudyOptions o;
    o.trials = 20;
    o.mics = 2;
    o.seconds = 1.0;
    o.jobs = 2;
    sim::BearingStudyResult r;
    std::string error;
    REQUIRE(sim::runBearingStudy(o, r, error));
    const sim::BearingSummary& s = r.summary;
    MESSAGE("2 mics, 20 trials: nearer of the two median " << s.best.medianDeg << " deg, p90 " << s.best.p90Deg
                                                           << "; reported median " << s.all.medianDeg
                                                           << "; mirror nearer in " << s.mirrorNearer);
    CHECK(s.ambiguous);
    for (const sim::BearingTrial& t : r.trials) {
        CHECK(t.ambiguous);
        CHECK(t.bestErrorDeg <= t.errorDeg);
        // The pair lies on the y axis: its mirror is the front/back flip, pi - bearing.
        CHECK(std::fabs(std::remainder(t.mirrorBearingRad - (M_PI - t.bearingRad), 2.0 * M_PI)) < 1e-4);
    }
    CHECK(s.best.medianDeg < 5.0);
    // Sources all around: the reported side is the wrong one about half of the time.
    CHECK(s.mirrorNearer >= 3);
    CHECK(s.mirrorNearer <= 17);
    CHECK(s.all.medianDeg > s.best.medianDeg);
}

TEST_CASE("bearing study: a trial depends only on (seed, trial), not on the thread count") {
    sim::BearingStudyOptions o;
    o.trials = 4;
    o.seconds = 0.5;
    o.maxSpeedMps = 1.0;
    o.maxYawRateRadps = 0.5;
    o.generatorShare = 0.3;
    std::string error;
    sim::BearingStudyResult one;
    sim::BearingStudyResult two;
    o.jobs = 1;
    REQUIRE(sim::runBearingStudy(o, one, error));
    o.jobs = 2;
    REQUIRE(sim::runBearingStudy(o, two, error));
    const sim::BearingTrial alone = sim::runBearingTrial(o, 3);
    for (int t = 0; t < 4; ++t) {
        CHECK(one.trials[t].bearingRad == two.trials[t].bearingRad);
        CHECK(one.trials[t].confidence == two.trials[t].confidence);
        CHECK(one.trials[t].snrDb == two.trials[t].snrDb);
    }
    CHECK(alone.bearingRad == one.trials[3].bearingRad);
    CHECK(alone.trueBearingRad == one.trials[3].trueBearingRad);
    two.seconds = one.seconds;  // the wall time is the one field that may differ
    CHECK(sim::bearingJson(one) == sim::bearingJson(two));
}

TEST_CASE("bearing study: median, nearest-rank p90 and max, and the summary splits confident trials") {
    const sim::ErrorStats odd = sim::errorStats({5.0, 1.0, 3.0});
    CHECK(odd.medianDeg == 3.0);
    CHECK(odd.p90Deg == 5.0);
    CHECK(odd.maxDeg == 5.0);
    std::vector<double> ten;
    for (int i = 10; i >= 1; --i) ten.push_back(i);
    const sim::ErrorStats even = sim::errorStats(ten);
    CHECK(even.medianDeg == 5.5);
    CHECK(even.p90Deg == 9.0);  // rank ceil(0.9 * 10) = 9
    CHECK(sim::errorStats({}).count == 0);

    std::vector<sim::BearingTrial> trials(4);
    const double errors[] = {1.0, 2.0, 40.0, 180.0};
    const double confidence[] = {0.9, 0.6, 0.5, 0.0};
    for (int i = 0; i < 4; ++i) {
        trials[i].valid = i < 3;
        trials[i].errorDeg = errors[i];
        trials[i].bestErrorDeg = errors[i];
        trials[i].confidence = confidence[i];
    }
    const sim::BearingSummary s = sim::summarise(trials);
    CHECK(s.invalid == 1);
    CHECK(s.all.count == 4);
    CHECK(s.confident.count == 2);  // above 0.5, not at it
    CHECK(s.confidentFraction == 0.5);
    CHECK(s.confident.maxDeg == 2.0);
}

TEST_CASE("bearing study: options outside their ranges are refused with a line naming the flag") {
    auto refused = [](auto edit, const char* flag) {
        sim::BearingStudyOptions o;
        edit(o);
        const std::string why = sim::checkBearingOptions(o);
        CAPTURE(why);
        return why.find(flag) != std::string::npos;
    };
    CHECK(sim::checkBearingOptions(sim::BearingStudyOptions{}).empty());
    CHECK(refused([](sim::BearingStudyOptions& o) { o.trials = 0; }, "--trials"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.mics = 5; }, "--mics"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.mics = 1; }, "--mics"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.sampleRateHz = 4000; }, "--rate"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.spacingM = NAN; }, "--spacing-m"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.spacingM = 1.5; }, "--spacing-m"));  // > 63 samples of travel
    CHECK(refused(
        [](sim::BearingStudyOptions& o) {
            o.snrMinDb = 8.0;
            o.snrMaxDb = 2.0;
        },
        "--snr-min"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.snrMaxDb = INFINITY; }, "--snr-max"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.seconds = 0.1; }, "--seconds"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.distanceMinM = 40.0; }, "--distance-min"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.maxSpeedMps = -1.0; }, "--max-speed"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.maxYawRateRadps = 9.0; }, "--max-yaw-rate"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.generatorShare = 1.0; }, "--generator-share"));
    CHECK(refused([](sim::BearingStudyOptions& o) { o.jobs = -1; }, "--jobs"));
    sim::BearingStudyOptions bad;
    bad.mics = 7;
    sim::BearingStudyResult r;
    std::string error;
    CHECK_FALSE(sim::runBearingStudy(bad, r, error));
    CHECK(error.find("--mics") != std::string::npos);
}
