// SPDX-License-Identifier: MIT
// The simulator's once-per-run audio analysis gives each tick exactly the z that the firmware's
// AudioRisk stage holds when the same audio arrives in real time through an AudioSource.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cstdio>
#include <vector>

#include "earshot/app/audio_risk.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "fakes/timeline_audio_source.hpp"
#include "hal_host/clocks.hpp"
#include "sil_support.hpp"

namespace {

/// Runs both paths over the first 20 s of paper-s2's audio; returns z per tick.
template <class Detector>
std::vector<float> compare(sim::DetectorKind kind, Detector detector) {
    const sim::Scenario s = siltest::load("paper-s2.toml");
    const int ticks = 200;  // 20 s: covers the 3-9 s burst and its release
    sim::RiskTimeline risk;
    std::string error;
    REQUIRE(sim::buildRiskTimeline(s, kind, ticks, sim::periodUs(s), "", risk, error));
    REQUIRE(risk.usesDetector);
    hal::host::SimClock clock;
    fakes::TimelineAudioSource source(risk.samples, risk.sampleRateHz, clock);
    // 64 chunks of 256 samples per tick = 1.05 s of 16 kHz audio: more than one 0.1 s tick needs.
    earshot::app::AudioRisk<Detector> stage(source, detector);
    std::vector<float> z;
    for (int k = 0; k <= ticks; ++k) {
        const earshot::app::RiskSample sample = stage.update();
        z.push_back(sample.z);
        CAPTURE(k);
        REQUIRE(z.back() == risk.zAtTick[static_cast<std::size_t>(k)]);
        // The fault flag too: the timeline's (empty: never faulted) is the stage's.
        const bool timelineFaulted =
            !risk.faultedAtTick.empty() && risk.faultedAtTick[static_cast<std::size_t>(k)] != 0;
        REQUIRE(sample.faulted == timelineFaulted);
        clock.advance(sim::periodUs(s));
    }
    CHECK(stage.faults().backlogTicks == 0u);
    CHECK(stage.faults().readErrors == 0u);
    return z;
}

int firstOn(const std::vector<float>& z) {
    for (std::size_t k = 0; k < z.size(); ++k) {
        if (z[k] > 0.5f) {
            return static_cast<int>(k);
        }
    }
    return -1;
}

}  // namespace

TEST_CASE("paper detector: precomputed z per tick equals the in-loop AudioRisk stage") {
    earshot::audio::DetectorConfig config;
    const std::vector<float> z = compare(sim::DetectorKind::Paper, earshot::audio::PaperDetector(config));
    // ON within 0.5 s of the 3 s onset. (Its release is erratic: OFF needs SNR < -1 dB and
    // f_peak < 0.12 together for 400 ms, rare in stationary noise; see docs/results.md.)
    CHECK(firstOn(z) >= 30);
    CHECK(firstOn(z) <= 35);
    CHECK(z[85] == 1.0f);
}

TEST_CASE("robust detector: precomputed z per tick equals the in-loop AudioRisk stage") {
    earshot::audio::RobustConfig config;
    const std::vector<float> z = compare(sim::DetectorKind::Robust, earshot::audio::RobustDetector(config));
    // ON within 0.3 s of the onset, OFF within 0.5 s of the 9 s end, and OFF afterwards.
    CHECK(firstOn(z) >= 30);
    CHECK(firstOn(z) <= 33);
    CHECK(z[85] == 1.0f);
    for (std::size_t k = 96; k < z.size(); ++k) {
        CAPTURE(k);
        CHECK(z[k] == 0.0f);
    }
}

namespace {

void put32(std::FILE* f, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) std::fputc(static_cast<int>((v >> (8 * i)) & 0xffu), f);
}
void put16(std::FILE* f, std::uint16_t v) {
    std::fputc(v & 0xff, f);
    std::fputc(v >> 8, f);
}

}  // namespace

TEST_CASE("a recording given with --audio gives the same z as the same samples in memory") {
    const sim::Scenario s = siltest::load("paper-s2.toml");
    const int ticks = 150;
    sim::RiskTimeline synthetic;
    std::string error;
    REQUIRE(sim::buildRiskTimeline(s, sim::DetectorKind::Robust, ticks, sim::periodUs(s), "", synthetic, error));
    // Write the synthetic signal as a 16-bit PCM WAV, then read it back as a recording.
    const std::string path = std::string("/tmp/earshot-sil-audio-") + std::to_string(::getpid()) + ".wav";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    const auto n = static_cast<std::uint32_t>(synthetic.samples.size());
    std::fputs("RIFF", f);
    put32(f, 36 + 2 * n);
    std::fputs("WAVEfmt ", f);
    put32(f, 16);
    put16(f, 1);
    put16(f, 1);
    put32(f, 16000);
    put32(f, 32000);
    put16(f, 2);
    put16(f, 16);
    std::fputs("data", f);
    put32(f, 2 * n);
    for (const std::int16_t x : synthetic.samples) put16(f, static_cast<std::uint16_t>(x));
    std::fclose(f);
    sim::RiskTimeline recorded;
    const bool ok =
        sim::buildRiskTimeline(s, sim::DetectorKind::Robust, ticks, sim::periodUs(s), path, recorded, error);
    std::remove(path.c_str());
    INFO(error);
    REQUIRE(ok);
    CHECK(recorded.sampleRateHz == 16000);
    CHECK(recorded.samples == synthetic.samples);
    CHECK(recorded.zAtTick == synthetic.zAtTick);
    // A missing recording is a one-line error naming it.
    CHECK_FALSE(sim::buildRiskTimeline(s, sim::DetectorKind::Robust, ticks, sim::periodUs(s), "/nonexistent.wav",
                                       recorded, error));
    CHECK(error.find("/nonexistent.wav") != std::string::npos);
    CHECK(error.find('\n') == std::string::npos);
}
