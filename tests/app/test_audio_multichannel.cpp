// SPDX-License-Identifier: MIT
// Multichannel audio through the risk stage and the board's DMA ring: the detector sees the
// frame means (against an independent mix in double precision), a source the stage cannot mix
// is a counted fault with the hazard assumed, and the ring moves whole frames only.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "board/audio_dma.hpp"
#include "earshot/app/audio_risk.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "lcg.hpp"

namespace app = earshot::app;
namespace audio = earshot::audio;

namespace {

/// Interleaved frames released `perRead` frames at a time (whole frames only).
class FramesSource final : public hal::AudioSource {
public:
    FramesSource(std::vector<std::int16_t> interleaved, int channels, int framesPerTick)
        : data_(std::move(interleaved)), channels_(channels), perTick_(framesPerTick) {}
    void tick() { released_ += perTick_; }
    hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override {
        out = hal::AudioRead{};
        ++reads_;
        const int total = static_cast<int>(data_.size()) / channels_;
        const int limit = released_ < total ? released_ : total;
        int frames = capacity / channels_;
        frames = frames < limit - position_ ? frames : limit - position_;
        for (int i = 0; i < frames * channels_; ++i) {
            buffer[i] = data_[static_cast<std::size_t>(position_ * channels_ + i)];
        }
        position_ += frames;
        out.samples = frames * channels_;
        return hal::Status::Ok;
    }
    int sampleRateHz() const override { return 16000; }
    int channels() const override { return reported_ >= 0 ? reported_ : channels_; }
    /// What channels() says (a faulty source may claim what it does not deliver).
    void reportChannels(int n) { reported_ = n; }
    [[nodiscard]] int reads() const { return reads_; }

private:
    std::vector<std::int16_t> data_;
    int channels_;
    int perTick_;
    int released_ = 0;
    int position_ = 0;
    int reported_ = -1;
    int reads_ = 0;
};

/// A jackhammer-like burst train on every channel, each with its own noise and gain, so that
/// the mean differs from any one channel.
std::vector<std::int16_t> scene(int channels, int frames) {
    support::Lcg rng{7};
    std::vector<std::int16_t> x(static_cast<std::size_t>(frames * channels));
    const double period = 16000.0 / 24.0;
    for (int f = 0; f < frames; ++f) {
        const double t = f / 16000.0;
        const double blow = (t > 2.0 && t < 5.0) ? 3000.0 * std::exp(-std::fmod(f, period) / 32.0) : 0.0;
        for (int c = 0; c < channels; ++c) {
            const double v = (0.5 + 0.25 * c) * blow * rng.normal() + 300.0 * rng.normal();
            x[static_cast<std::size_t>(f * channels + c)] =
                static_cast<std::int16_t>(std::lround(std::fmax(-32768.0, std::fmin(32767.0, v))));
        }
    }
    return x;
}

/// A detector that keeps every sample it is given (the stage's output, compared exactly).
struct RecordingDetector {
    std::vector<std::int16_t> samples;
    int missing = 0;
    template <class Sink>
    void process(const std::int16_t* x, int n, Sink&&) {
        samples.insert(samples.end(), x, x + n);
    }
    template <class Sink>
    void noteMissing(int n, Sink&&) {
        missing += n;
    }
    [[nodiscard]] std::uint8_t state() const { return 0; }
};

}  // namespace

TEST_CASE("AudioRisk hands the detector each frame's mean, rounded to nearest with ties away from zero") {
    // 2, 3 and 4 channels through a stage that mixes up to 4: every remainder of the sum,
    // both signs, the extremes, and random frames; the oracle rounds the double mean.
    for (int channels : {2, 3, 4}) {
        std::vector<std::int16_t> x;
        std::vector<std::int16_t> expected;
        auto frame = [&](const std::vector<int>& v) {
            double sum = 0.0;
            for (int c = 0; c < channels; ++c) {
                const int s = v[static_cast<std::size_t>(c) % v.size()];
                x.push_back(static_cast<std::int16_t>(s));
                sum += s;
            }
            expected.push_back(static_cast<std::int16_t>(std::lround(sum / channels)));  // ties away from zero
        };
        for (int r = -2 * channels; r <= 2 * channels; ++r) {  // sums r, r +- channels: every remainder
            std::vector<int> v(static_cast<std::size_t>(channels), 0);
            v[0] = r;
            frame(v);
            v[0] = r + 1000 * channels;
            frame(v);
            v[0] = r - 1000 * channels;
            frame(v);
        }
        frame({32767});
        frame({-32768});
        frame({32767, -32768});
        support::Lcg rng{static_cast<std::uint64_t>(channels)};
        for (int f = 0; f < 2000; ++f) {
            std::vector<int> v;
            for (int c = 0; c < channels; ++c) {
                v.push_back(static_cast<int>(std::lround(rng.uniform() * 65535.0 - 32768.0)));
            }
            frame(v);
        }
        FramesSource source(x, channels, static_cast<int>(expected.size()));
        RecordingDetector det;
        app::AudioRisk<RecordingDetector, 256, 64, 4> stage(source, det);
        source.tick();
        (void)stage.update();
        INFO(channels << " channels");
        REQUIRE(det.samples.size() == expected.size());
        for (std::size_t i = 0; i < expected.size(); ++i) {
            REQUIRE(det.samples[i] == expected[i]);
        }
        CHECK(stage.faults().channelErrors == 0);
    }
}

TEST_CASE("AudioRisk with a 4-channel source: tick for tick the risk of the mono stream of its frame means") {
    constexpr int kChannels = 4;
    constexpr int kFrames = 16000 * 7;
    const auto x = scene(kChannels, kFrames);
    std::vector<std::int16_t> mono(kFrames);
    for (int f = 0; f < kFrames; ++f) {
        double sum = 0.0;
        for (int c = 0; c < kChannels; ++c) {
            sum += x[static_cast<std::size_t>(f * kChannels + c)];
        }
        mono[static_cast<std::size_t>(f)] = static_cast<std::int16_t>(std::lround(sum / kChannels));  // ties away
    }
    FramesSource multi(x, kChannels, 160);
    FramesSource single(mono, 1, 160);
    audio::RobustDetector detMulti;
    audio::RobustDetector detMono;
    app::AudioRisk<audio::RobustDetector, 256, 64, 4> stageMulti(multi, detMulti);
    app::AudioRisk<audio::RobustDetector> stageMono(single, detMono);
    int onTicks = 0;
    for (int k = 0; k < kFrames / 160; ++k) {
        multi.tick();
        single.tick();
        const app::RiskSample a = stageMulti.update();
        const app::RiskSample b = stageMono.update();
        REQUIRE(a.z == b.z);
        REQUIRE(a.faulted == b.faulted);
        onTicks += a.z > 0.5f ? 1 : 0;
    }
    CHECK(stageMulti.hops() == stageMono.hops());
    CHECK(onTicks > 100);  // the burst is heard
    CHECK(stageMulti.faults().channelErrors == 0);
}

TEST_CASE("A source with more channels than the stage can mix, or none: nothing read, z = 1, faulted, counted") {
    for (int channels : {5, 0}) {
        FramesSource source(scene(5, 1600), channels == 0 ? 5 : channels, 160);
        source.reportChannels(channels);
        audio::RobustDetector det;
        app::AudioRisk<audio::RobustDetector, 256, 64, 4> stage(source, det);
        source.tick();
        const app::RiskSample s = stage.update();
        INFO(channels << " channels");
        CHECK(s.z == 1.0f);
        CHECK(s.faulted);
        CHECK(stage.faulted());
        CHECK(stage.faults().channelErrors == 1);
        CHECK(stage.hops() == 0);
        CHECK(source.reads() == 0);
    }
}

TEST_CASE("The DMA ring moves whole interleaved frames, and reports dropped blocks in frames") {
    constexpr std::uint32_t kChannels = 3;
    constexpr std::uint32_t kFrames = 1000;
    std::vector<std::int16_t> clip(kFrames * kChannels);
    for (std::size_t i = 0; i < clip.size(); ++i) {
        clip[i] = static_cast<std::int16_t>(i % 30000);
    }
    earshot::mps2::AudioRing ring;
    earshot::mps2::ClipDma dma(clip.data(), kFrames, ring, 16, kChannels);
    earshot::mps2::DmaAudioSource source(ring, dma, 16000);
    CHECK(source.channels() == 3);
    std::vector<std::int16_t> got;
    std::vector<std::int16_t> buffer(64);
    std::uint32_t missing = 0;
    int step = 0;
    while (!dma.exhausted() || got.size() / kChannels + missing < kFrames) {
        // The producer runs ahead now and then, so the ring (512 samples = 170 frames) overflows.
        const int bursts = (step % 7 == 0) ? 14 : 1;
        for (int b = 0; b < bursts; ++b) {
            dma.onInterrupt();
        }
        source.setHorizon(dma.produced());
        hal::AudioRead out{};
        const int capacity = 7 + (step % 5) * 11;  // rarely a multiple of 3
        (void)source.read(buffer.data(), capacity, out);
        REQUIRE(out.samples % static_cast<int>(kChannels) == 0);
        REQUIRE(out.samples <= capacity);
        missing += static_cast<std::uint32_t>(out.missingSamples);
        got.insert(got.end(), buffer.begin(), buffer.begin() + out.samples);
        REQUIRE(++step < 100000);
    }
    CHECK(missing == dma.dropped());
    CHECK(missing > 0);
    CHECK(got.size() / kChannels + missing == kFrames);
    // What arrived is the clip's frames in order, whole, with the dropped blocks left out.
    std::size_t at = 0;
    for (std::size_t f = 0; f < got.size() / kChannels; ++f) {
        const std::int16_t first = got[f * kChannels];
        while (at < kFrames && clip[at * kChannels] != first) {
            ++at;
        }
        REQUIRE(at < kFrames);
        for (std::uint32_t c = 0; c < kChannels; ++c) {
            REQUIRE(got[f * kChannels + c] == clip[at * kChannels + c]);
        }
        ++at;
    }
}
