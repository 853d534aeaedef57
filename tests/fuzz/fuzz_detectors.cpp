// SPDX-License-Identifier: MIT
// libFuzzer target: the jackhammer detectors (Paper, Robust, Energy) on arbitrary samples, with
// arbitrary configuration values (out-of-range ones are documented to be clamped) and dropped
// samples (noteMissing). The input is a short header, then a pattern of raw float/int16 bit
// patterns replayed up to 64 times (at most 8192 samples), so a few hundred bytes drive half a
// second of audio.
// Property: no crash, no sanitizer report; every hop reports state 0 or 1 and fault 0, 1 or 2;
// a hop without a fault flag has finite cues; state() agrees with the last hop; after a long
// enough run of invalid samples the fail-safe forces state 1 (z = 1: assume risk).
#include <cmath>
#include <cstring>
#include <vector>

#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/limits.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "fuzz_input.hpp"

namespace audio = earshot::audio;

namespace {

constexpr std::size_t kMaxSamples = 8192;

struct Checker {
    std::uint8_t lastState = 0;
    std::uint8_t lastFault = 0;
    long hops = 0;
    void operator()(const audio::HopReport& r) {
        fuzz::require(r.state == 0 || r.state == 1);
        fuzz::require(r.fault <= 2);
        if (r.fault == 0) {
            fuzz::require(std::isfinite(r.snrDb) && std::isfinite(r.periodicity) && std::isfinite(r.impulsiveness) &&
                          std::isfinite(r.score) && std::isfinite(r.rms) && std::isfinite(r.floorRms) &&
                          std::isfinite(r.shape));
            fuzz::require(r.score >= 0.0f && r.score <= 1.0f);
        }
        lastState = r.state;
        lastFault = r.fault;
        ++hops;
    }
};

float configValue(fuzz::Bytes& bytes, float fallback) {
    // One byte in four perturbs the value with a raw float (NaN, Inf, huge, negative ...).
    const std::uint8_t pick = bytes.take<std::uint8_t>();
    const float raw = bytes.take<float>();
    return (pick & 3u) == 0 ? raw : fallback;
}

template <class Detector>
void drive(Detector& detector, fuzz::Bytes& bytes, const std::uint8_t* pattern, std::size_t patternSize, int repeats,
           bool defaultTimeout) {
    Checker check;
    const bool asInt16 = (bytes.take<std::uint8_t>() & 1u) != 0;
    const int missingEvery = bytes.take<std::uint8_t>();  // 0: never
    const int missingCount = bytes.take<std::uint16_t>() % 4096;
    std::vector<float> floats(patternSize / sizeof(float));
    std::vector<std::int16_t> ints(patternSize / sizeof(std::int16_t));
    if (!floats.empty()) {
        std::memcpy(floats.data(), pattern, floats.size() * sizeof(float));
    }
    if (!ints.empty()) {
        std::memcpy(ints.data(), pattern, ints.size() * sizeof(std::int16_t));
    }
    bool allInvalid = !floats.empty() && !asInt16;
    for (const float x : floats) {
        allInvalid = allInvalid && !(x <= audio::kMaxAbsSample && x >= -audio::kMaxAbsSample);
    }
    // Bounded work per input (about 1 s of audio): throughput matters more than length here.
    const std::size_t perRepeat = asInt16 ? ints.size() : floats.size();
    if (perRepeat > 0 && perRepeat * static_cast<std::size_t>(repeats) > kMaxSamples) {
        repeats = static_cast<int>(kMaxSamples / perRepeat);
        repeats = repeats < 1 ? 1 : repeats;
    }
    for (int r = 0; r < repeats; ++r) {
        if (asInt16) {
            detector.process(ints.data(), static_cast<int>(ints.size()), check);
        } else {
            detector.process(floats.data(), static_cast<int>(floats.size()), check);
        }
        if (missingEvery > 0 && r % missingEvery == 0) {
            detector.noteMissing(missingCount, check);
        }
        fuzz::require(detector.state() == 0 || detector.state() == 1);
    }
    if (check.hops > 0) {
        fuzz::require(detector.state() == check.lastState);
    }
    // Invalid samples only, with the default 100 ms fault timeout: the fail-safe must hold the
    // output ON after 6000 of them (the timeout is at most 4800 samples, at 48 kHz, plus one hop
    // of at most 480).
    const long samples = static_cast<long>(floats.size()) * repeats;
    if (defaultTimeout && allInvalid && samples > 6000L) {
        fuzz::require(detector.state() == 1);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    constexpr std::size_t kHeader = 48;
    if (size < kHeader) {
        return 0;
    }
    fuzz::Bytes bytes(data, kHeader);
    const int which = bytes.take<std::uint8_t>() % 3;
    const int repeats = 1 + bytes.take<std::uint8_t>() % 64;
    static constexpr int kRates[] = {8000, 16000, 22050, 44100, 48000, 7999, 48001, 0};
    const int rate = kRates[bytes.take<std::uint8_t>() % 8];
    const std::uint8_t* pattern = data + kHeader;
    const std::size_t patternSize = size - kHeader > 8192 ? 8192 : size - kHeader;
    if (which == 0) {
        audio::DetectorConfig c;
        c.sampleRateHz = rate;
        c.frameMs = configValue(bytes, c.frameMs);
        c.hopMs = configValue(bytes, c.hopMs);
        c.snrOnDb = configValue(bytes, c.snrOnDb);
        c.faultTimeoutMs = configValue(bytes, c.faultTimeoutMs);
        const bool defaultTimeout = c.faultTimeoutMs == audio::DetectorConfig{}.faultTimeoutMs;
        audio::PaperDetector detector(c);
        drive(detector, bytes, pattern, patternSize, repeats, defaultTimeout);
    } else if (which == 1) {
        audio::RobustConfig c;
        c.sampleRateHz = rate;
        c.hopMs = configValue(bytes, c.hopMs);
        c.highPassHz = configValue(bytes, c.highPassHz);
        c.scoreOn = configValue(bytes, c.scoreOn);
        c.faultTimeoutMs = configValue(bytes, c.faultTimeoutMs);
        const bool defaultTimeout = c.faultTimeoutMs == audio::RobustConfig{}.faultTimeoutMs;
        audio::RobustDetector detector(c);
        drive(detector, bytes, pattern, patternSize, repeats, defaultTimeout);
    } else {
        audio::EnergyConfig c;
        c.sampleRateHz = rate;
        c.frameMs = configValue(bytes, c.frameMs);
        c.onDb = configValue(bytes, c.onDb);
        c.faultTimeoutMs = configValue(bytes, c.faultTimeoutMs);
        const bool defaultTimeout = c.faultTimeoutMs == audio::EnergyConfig{}.faultTimeoutMs;
        audio::EnergyDetector detector(c);
        drive(detector, bytes, pattern, patternSize, repeats, defaultTimeout);
    }
    return 0;
}
