// SPDX-License-Identifier: MIT
// Instructions per second of 4-channel 16 kHz audio for the bearing estimator
// (CompactBearingEstimator, the default config: a 10 cm square, 512-point FFT), alone and with
// the RobustDetector on channel 0, counted with SysTick under QEMU -icount shift=0 over every
// whole second. The audio is synthesised on the target, block by block: a jackhammer-like train
// of blows (22 Hz, 5 % jitter; each blow a broadband click of short damped partials plus three
// ringing ones) arriving as a plane wave from kTrueBearingDeg, with each microphone's exact
// fractional far-field delay, plus independent noise per channel. The synthesis is not counted:
// each second is synthesised again from the same generator state and counted alone, and that
// count is subtracted. Fed in 64-frame interleaved int16 blocks as an audio DMA delivers them;
// the detector's count includes taking channel 0 out of the interleaved block. Exit status: 0
// when the worst second of estimator plus detector is <= 8,000,000 instructions and the final
// estimate is valid and within 10 degrees of the synthesised direction, 1 otherwise, 2 when the
// counter is not counting instructions. Instructions are not cycles (see docs/firmware.md).
#include <cmath>
#include <cstdint>

#include "board/console.hpp"
#include "board/measure.hpp"
#include "board/systick.hpp"
#include "earshot/audio/bearing_estimator.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "earshot/math/scalar.hpp"
#include "earshot/math/trig.hpp"

namespace {

namespace audio = earshot::audio;
namespace math = earshot::math;
using earshot::mps2::InstructionCounter;
using earshot::mps2::Line;

constexpr std::uint32_t kTargetPerSecond = 8000000u;  // estimator + detector, 4 channels
constexpr float kMaxErrorDeg = 10.0f;
constexpr float kTrueBearingDeg = 130.0f;
constexpr int kSeconds = 8;
constexpr int kRate = 16000;
constexpr int kMics = 4;
constexpr int kBlock = 64;  // frames per block

// The source: kClick short partials, log-spaced over the GCC band, and kRing ringing ones.
constexpr int kClick = 11;
constexpr int kRing = 3;
constexpr int kPartials = kClick + kRing;
constexpr float kClickLowHz = 600.0f;
constexpr float kClickRatio = 1.25f;         // 600 Hz * 1.25^10 = 5.6 kHz
constexpr float kClickDecaySamples = 16.0f;  // 1 ms
constexpr float kRingHz[kRing] = {1700.0f, 2900.0f, 4300.0f};
constexpr float kRingDecaySamples[kRing] = {96.0f, 128.0f, 160.0f};  // 6-10 ms
constexpr float kBlowRateHz = 22.0f;
constexpr float kUnit = 1500.0f;      // partial amplitude scale [int16 counts]
constexpr float kNoiseUnit = 160.0f;  // per-channel noise: RMS = kNoiseUnit * sqrt(4/3)

/// xorshift32: uniform in [-1, 1).
class Noise {
public:
    float uniform() {
        state_ ^= state_ << 13;
        state_ ^= state_ >> 17;
        state_ ^= state_ << 5;
        return static_cast<float>(static_cast<std::int32_t>(state_)) * (1.0f / 2147483648.0f);
    }

private:
    std::uint32_t state_ = 0x2545F491u;
};

/// The plane wave: per microphone and partial a damped resonator y[n] = a1 y[n-1] + a2 y[n-2]
/// (a1 = 2 r cos w, a2 = -r^2, r = e^{-1/tau}). A blow at source time T adds, from the first
/// sample n0 >= T + d_m, the damped sinusoid A e^{-u/tau} sin(w u + phi), u = n - T - d_m: by
/// linearity its values at n0 - 1 and n0 - 2 are added to the state just before n0, so every
/// microphone gets the exact fractional delay d_m and overlapping tails add up.
class PlaneWave {
public:
    PlaneWave(const audio::BearingConfig& config, float bearingRad) {
        const math::SinCos u = math::sinCos(bearingRad);
        for (int m = 0; m < kMics; ++m) {
            const audio::MicPosition& p = config.mics[static_cast<unsigned>(m)];
            delay_[m] = -(p.xM * u.cos + p.yM * u.sin) * static_cast<float>(kRate) / config.speedOfSoundMps;
        }
        float f = kClickLowHz;
        for (int k = 0; k < kPartials; ++k) {
            const bool click = k < kClick;
            omega_[k] = math::kTwoPi * (click ? f : kRingHz[k - kClick]) / static_cast<float>(kRate);
            decay_[k] = click ? kClickDecaySamples : kRingDecaySamples[k - kClick];
            r_[k] = math::expNeg(1.0f / decay_[k]);
            a1_[k] = 2.0f * r_[k] * math::cos(omega_[k]);
            a2_[k] = -r_[k] * r_[k];
            f *= click ? kClickRatio : 1.0f;
        }
        scheduleBlow(100);
    }

    /// The next kBlock interleaved frames; adds the clean signal's and the noise's energy on
    /// channel 0 to the running sums. Out of line, so that every replay runs the same code.
    [[gnu::noinline]] void fill(std::int16_t* out) {
        for (int i = 0; i < kBlock; ++i, ++n_) {
            for (int m = 0; m < kMics; ++m) {
                if (pending_[m] && n_ == n0_[m]) {
                    inject(m);
                }
                float s = 0.0f;
                for (int k = 0; k < kPartials; ++k) {
                    const float y = a1_[k] * y1_[m][k] + a2_[k] * y2_[m][k];
                    y2_[m][k] = y1_[m][k];
                    y1_[m][k] = y;
                    s += y;
                }
                const float v =
                    kNoiseUnit * (noise_.uniform() + noise_.uniform() + noise_.uniform() + noise_.uniform());
                if (m == 0) {
                    signalEnergy_ += s * s;
                    noiseEnergy_ += v * v;
                }
                const float x = s + v;
                out[i * kMics + m] =
                    static_cast<std::int16_t>(x > 32767.0f ? 32767.0f : (x < -32768.0f ? -32768.0f : x));
            }
            if (!pending_[0] && !pending_[1] && !pending_[2] && !pending_[3]) {
                const float period = static_cast<float>(kRate) / kBlowRateHz * (1.0f + 0.05f * noise_.uniform());
                scheduleBlow(start_ + period);
            }
        }
    }

    [[nodiscard]] std::uint32_t blows() const { return blows_; }
    [[nodiscard]] float signalEnergy() const { return signalEnergy_; }
    [[nodiscard]] float noiseEnergy() const { return noiseEnergy_; }

private:
    void scheduleBlow(float start) {
        start_ = start;
        const auto whole = static_cast<std::int32_t>(start);
        const float frac = start - static_cast<float>(whole);
        for (int m = 0; m < kMics; ++m) {
            const float t = frac + delay_[m];                      // |delay| < 4 samples
            auto first = static_cast<std::int32_t>(t + 8.0f) - 8;  // floor
            first += static_cast<float>(first) < t ? 1 : 0;        // ceil
            n0_[m] = whole + first;
            u0_[m] = static_cast<float>(first) - t;  // in [0, 1)
            pending_[m] = true;
        }
        for (int k = 0; k < kPartials; ++k) {
            const float spread =
                k < kClick ? 0.5f + 0.25f * (noise_.uniform() + 1.0f) : 0.3f + 0.1f * (noise_.uniform() + 1.0f);
            amp_[k] = kUnit * spread;
            phase_[k] = math::kPi * noise_.uniform();
        }
        ++blows_;
    }

    void inject(int m) {
        for (int k = 0; k < kPartials; ++k) {
            const float u = u0_[m];
            const float a = amp_[k] * math::expNeg(u / decay_[k]);
            y1_[m][k] += a / r_[k] * math::sin(omega_[k] * (u - 1.0f) + phase_[k]);
            y2_[m][k] += a / (r_[k] * r_[k]) * math::sin(omega_[k] * (u - 2.0f) + phase_[k]);
        }
        pending_[m] = false;
    }

    float delay_[kMics]{};
    float omega_[kPartials]{};
    float decay_[kPartials]{};
    float r_[kPartials]{};
    float a1_[kPartials]{};
    float a2_[kPartials]{};
    float amp_[kPartials]{};
    float phase_[kPartials]{};
    float y1_[kMics][kPartials]{};
    float y2_[kMics][kPartials]{};
    std::int32_t n0_[kMics]{};
    float u0_[kMics]{};
    bool pending_[kMics]{};
    float start_ = 0.0f;
    std::int32_t n_ = 0;
    std::uint32_t blows_ = 0;
    float signalEnergy_ = 0.0f;
    float noiseEnergy_ = 0.0f;
    Noise noise_;
};

struct Seconds {
    std::uint32_t worst = 0;
    std::uint32_t worstSecond = 0;
    std::uint64_t total = 0;
    void add(std::uint32_t second, std::uint32_t insns) {
        total += insns;
        if (insns > worst) {
            worst = insns;
            worstSecond = second;
        }
    }
};

const audio::BearingConfig kConfig{};
audio::CompactBearingEstimator gEstimator{kConfig};
audio::RobustDetector gDetector;
PlaneWave gWave{kConfig, kTrueBearingDeg* math::kPi / 180.0f};
PlaneWave gReplay = gWave;
std::int16_t gBlock[kBlock * kMics];
std::int16_t gMono[kBlock];
volatile std::uint32_t gOnHops = 0;

void printSeconds(const char* name, const Seconds& s, bool withTarget) {
    Line line;
    line.text(name)
        .text(" seconds=")
        .u32(static_cast<std::uint32_t>(kSeconds))
        .text(" max_insns_per_s=")
        .u32(s.worst)
        .text(" (second ")
        .u32(s.worstSecond)
        .text(") mean_insns_per_s=")
        .u32(static_cast<std::uint32_t>(s.total / kSeconds));
    if (withTarget) {
        line.text(" target=").u32(kTargetPerSecond).text(s.worst <= kTargetPerSecond ? " ok" : " OVER");
    }
    line.flush();
}

}  // namespace

int main() {
    return earshot::mps2::runBenchmark([](InstructionCounter& counter) {
        Seconds bearing;    // (a) the estimator alone
        Seconds detector;   // the detector alone, with taking channel 0 out of the block
        Seconds both;       // (b)
        Seconds synthesis;  // what is subtracted
        std::uint32_t hops = 0;
        constexpr int kBlocks = kRate / kBlock;
        for (int s = 0; s < kSeconds; ++s) {
            // Whole seconds, one counted region each (+-40 instructions). The same second is
            // synthesised three times from the same generator state (the synthesis alone, then
            // with the estimator, then with the detector), and the synthesis count, identical in
            // every replay, is subtracted from the other two.
            gReplay = gWave;
            const std::uint32_t synth = earshot::mps2::countInstructions(counter, [] {
                for (int b = 0; b < kBlocks; ++b) {
                    gReplay.fill(gBlock);
                }
            });
            gReplay = gWave;
            const std::uint32_t withBearing = earshot::mps2::countInstructions(counter, [] {
                for (int b = 0; b < kBlocks; ++b) {
                    gReplay.fill(gBlock);
                    gEstimator.process(gBlock, kBlock, kMics);
                }
            });
            const std::uint32_t withDetector = earshot::mps2::countInstructions(counter, [&hops] {
                for (int b = 0; b < kBlocks; ++b) {
                    gWave.fill(gBlock);
                    for (int i = 0; i < kBlock; ++i) {
                        gMono[i] = gBlock[i * kMics];
                    }
                    gDetector.process(gMono, kBlock, [&hops](const audio::HopReport& hop) {
                        ++hops;
                        gOnHops = gOnHops + hop.state;
                    });
                }
            });
            const std::uint32_t bearingInsns = withBearing - synth;
            const std::uint32_t detectorInsns = withDetector - synth;
            const auto second = static_cast<std::uint32_t>(s);
            synthesis.add(second, synth);
            bearing.add(second, bearingInsns);
            detector.add(second, detectorInsns);
            both.add(second, bearingInsns + detectorInsns);
        }
        printSeconds("doa-bearing", bearing, false);
        printSeconds("doa-detector-ch0", detector, false);
        printSeconds("doa-bearing+detector", both, true);
        printSeconds("doa-synthesis-not-counted", synthesis, false);

        const audio::BearingEstimate& e = gEstimator.estimate();
        const float bearingDeg = e.bearingRad * 180.0f / math::kPi;
        const float errorDeg =
            math::wrapAngle((e.bearingRad - kTrueBearingDeg * math::kPi / 180.0f)) * 180.0f / math::kPi;
        const float absErrorDeg = errorDeg < 0.0f ? -errorDeg : errorDeg;
        const bool estimateOk = gEstimator.valid() && e.valid && absErrorDeg <= kMaxErrorDeg;
        Line line;
        line.text("doa-estimate bearing_deg=")
            .fixed(bearingDeg, 2)
            .text(" true_deg=")
            .fixed(kTrueBearingDeg, 2)
            .text(" error_deg=")
            .fixed(absErrorDeg, 2)
            .text(" confidence=")
            .fixed(e.confidence, 3)
            .text(" updates=")
            .u32(e.updates)
            .text(" skipped=")
            .u32(gEstimator.skippedFrames())
            .text(estimateOk ? " ok" : " WRONG");
        line.flush();
        line.text("doa-setup estimator_bytes=")
            .u32(sizeof gEstimator)
            .text(" detector_bytes=")
            .u32(sizeof gDetector)
            .text(" mics=")
            .u32(static_cast<std::uint32_t>(gEstimator.micCount()))
            .text(" fft=")
            .u32(static_cast<std::uint32_t>(gEstimator.fftSize()))
            .text(" blows=")
            .u32(gWave.blows())
            .text(" ch0_signal_rms=")
            .fixed(std::sqrt(gWave.signalEnergy() / static_cast<float>(kSeconds * kRate)), 0)
            .text(" ch0_noise_rms=")
            .fixed(std::sqrt(gWave.noiseEnergy() / static_cast<float>(kSeconds * kRate)), 0)
            .text(" hops=")
            .u32(hops)
            .text(" on_hops=")
            .u32(gOnHops)
            .text(" (instructions, not cycles)");
        line.flush();
        return both.worst <= kTargetPerSecond && estimateOk ? 0 : 1;
    });
}
