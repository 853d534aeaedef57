// SPDX-License-Identifier: MIT
#pragma once
// Whole passes of an audio detector over a clip, as audio_bench and loop_bench both take them.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "bench_clock.hpp"
#include "earshot/audio/energy_detector.hpp"
#include "earshot/audio/hop_report.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"

namespace bench {

struct DetectorPasses {
    double nsPerAudioSecond = 0.0;     ///< median pass
    double minNsPerAudioSecond = 0.0;  ///< fastest pass (least disturbed by other load)
    double onFraction = 0.0;           ///< hops reported ON, of all hops of a pass
};

/// `passes` passes, each with a fresh detector fed `chunk` samples per call, each timed whole.
template <class Detector, class Config, class Sample>
DetectorPasses timeDetectorPasses(const Config& cfg, const std::vector<Sample>& x, int rate, int passes,
                                  std::size_t chunk, const TscTimer& timer) {
    std::vector<double> perPass;
    std::uint64_t on = 0;
    std::uint64_t hops = 0;
    auto sink = [&](const earshot::audio::HopReport& r) {
        on += r.state;
        ++hops;
    };
    for (int p = 0; p < passes; ++p) {
        Detector det(cfg);
        on = 0;
        hops = 0;
        const auto t0 = ticksBegin();
        for (std::size_t i = 0; i < x.size(); i += chunk) {
            det.process(x.data() + i, static_cast<int>(std::min(chunk, x.size() - i)), sink);
        }
        const auto t1 = ticksEnd();
        perPass.push_back(timer.spanNs(t0, t1));
    }
    std::sort(perPass.begin(), perPass.end());
    const double audioSeconds = static_cast<double>(x.size()) / rate;
    DetectorPasses out;
    out.nsPerAudioSecond = perPass[perPass.size() / 2] / audioSeconds;
    out.minNsPerAudioSecond = perPass.front() / audioSeconds;
    out.onFraction = hops > 0 ? static_cast<double>(on) / static_cast<double>(hops) : 0.0;
    return out;
}

/// Calls fn(name, std::type_identity<Detector>{}, config) for the paper, robust and energy
/// detectors, each with its default configuration at `rate`.
template <class Fn>
void forEachDetector(int rate, Fn&& fn) {
    namespace audio = earshot::audio;
    audio::DetectorConfig paper;
    paper.sampleRateHz = rate;
    fn("paper", std::type_identity<audio::PaperDetector>{}, paper);
    audio::RobustConfig robust;
    robust.sampleRateHz = rate;
    fn("robust", std::type_identity<audio::RobustDetector>{}, robust);
    audio::EnergyConfig energy;
    energy.sampleRateHz = rate;
    fn("energy", std::type_identity<audio::EnergyDetector>{}, energy);
}

}  // namespace bench
