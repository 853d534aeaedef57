// SPDX-License-Identifier: MIT
#include "sim/risk_timeline.hpp"

#include <cmath>

#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "earshot/timing/control_period.hpp"
#include "sim/jackhammer_synth.hpp"
#include "sim/recording.hpp"

namespace sim {

const char* detectorName(DetectorKind kind) { return kind == DetectorKind::Paper ? "paper" : "robust"; }

std::vector<int> lastHopPerTick(int hopCount, int hopSamples, int sampleRateHz, int ticks, std::uint32_t periodUs) {
    std::vector<int> last(static_cast<std::size_t>(ticks) + 1, -1);
    for (int k = 0; k <= ticks && hopCount > 0; ++k) {
        // Same arithmetic as the audio sources: the samples arrived by the tick.
        const std::uint64_t arrived = earshot::samplesArrivedBy(static_cast<std::uint64_t>(k) * periodUs,
                                                                static_cast<std::uint32_t>(sampleRateHz));
        const std::uint64_t hopsDone = arrived / static_cast<std::uint64_t>(hopSamples);
        if (hopsDone == 0) {
            continue;
        }
        const std::uint64_t hop = hopsDone - 1;
        last[static_cast<std::size_t>(k)] =
            hop < static_cast<std::uint64_t>(hopCount) ? static_cast<int>(hop) : hopCount - 1;
    }
    return last;
}

namespace {

template <class Detector>
void analyse(Detector& detector, const std::vector<std::int16_t>& samples, RiskTimeline& out) {
    const double rate = detector.sampleRateHz();
    auto sink = [&](const earshot::audio::HopReport& hop) {
        HopCue cue;
        cue.endS = static_cast<double>(hop.endSample) / rate;
        cue.snrDb = hop.snrDb;
        cue.periodicity = hop.periodicity;
        cue.impulsiveness = hop.impulsiveness;
        cue.score = hop.score;
        cue.state = hop.state;
        cue.fault = hop.fault;
        out.hops.push_back(cue);
    };
    detector.process(samples.data(), static_cast<int>(samples.size()), sink);
    out.detectorFaults = detector.faultCount();
}

/// Runs a Detector made from `config` at the signal's rate over it; false if it cannot take the rate.
template <class Detector, class Config>
bool analyseWith(const char* name, Config config, RiskTimeline& out, int& hopSamples, std::string& error) {
    config.sampleRateHz = out.sampleRateHz;
    Detector detector(config);
    if (!detector.valid()) {
        error = std::string(name) + " detector: unsupported sample rate " + std::to_string(out.sampleRateHz) + " Hz";
        return false;
    }
    analyse(detector, out.samples, out);
    hopSamples = detector.hopSamples();
    return true;
}

}  // namespace

bool buildRiskTimeline(const Scenario& scenario, DetectorKind detectorKind, int ticks, std::uint32_t periodUs,
                       const std::string& audioOverride, RiskTimeline& out, std::string& error) {
    out = RiskTimeline{};
    const AudioSpec& audio = scenario.audio;
    const double durationS = static_cast<double>(ticks) * periodUs * 1e-6 + 1.0;
    if (audioOverride.empty() && audio.kind == AudioKind::None) {
        out.zAtTick.assign(static_cast<std::size_t>(ticks) + 1, 0.0f);
        out.description = "no audio (z = 0)";
        return true;
    }
    if (audioOverride.empty() && audio.kind == AudioKind::Timeline && audio.render == AudioRender::Ideal) {
        out.truthOnS = audio.onIntervalsS;
        out.zAtTick.assign(static_cast<std::size_t>(ticks) + 1, 0.0f);
        for (int k = 0; k <= ticks; ++k) {
            const double t = static_cast<double>(k) * periodUs * 1e-6;
            for (const auto& [a, b] : audio.onIntervalsS) {
                if (t >= a && t < b) {
                    out.zAtTick[static_cast<std::size_t>(k)] = 1.0f;
                }
            }
        }
        out.description = "ideal on/off timeline (no detector)";
        return true;
    }
    if (!audioOverride.empty() || audio.kind == AudioKind::File) {
        const std::string file = audioOverride.empty() ? audio.file : audioOverride;
        const double offsetS = audioOverride.empty() ? audio.offsetS : 0.0;
        if (!readAudioFile(file, offsetS, durationS, out.samples, out.sampleRateHz, error)) {
            return false;
        }
        out.description = "file " + file + " from " + std::to_string(offsetS) + " s";
    } else {
        SynthSpec spec;
        spec.sampleRateHz = audio.sampleRateHz;
        spec.durationS = durationS;
        spec.onIntervalsS = audio.onIntervalsS;
        spec.snrDb = audio.snrDb;
        spec.blowRateHz = audio.blowRateHz;
        spec.seed = audio.seed;
        out.samples = renderJackhammer(spec);
        out.sampleRateHz = audio.sampleRateHz;
        out.truthOnS = audio.onIntervalsS;
        out.description = "timeline rendered as a synthetic jackhammer";
    }
    out.usesDetector = true;
    out.description += std::string(", ") + detectorName(detectorKind) + " detector";
    int hopSamples = 0;
    const bool analysed = detectorKind == DetectorKind::Paper
                              ? analyseWith<earshot::audio::PaperDetector>("paper", earshot::audio::DetectorConfig{},
                                                                           out, hopSamples, error)
                              : analyseWith<earshot::audio::RobustDetector>("robust", earshot::audio::RobustConfig{},
                                                                            out, hopSamples, error);
    if (!analysed) {
        return false;
    }
    // Tick k holds the last hop that ended by then: its state is z, and its fail-safe (fault code
    // 2: invalid or missing samples for the fault timeout) is what AudioRisk::faulted() reports.
    const std::vector<int> last =
        lastHopPerTick(static_cast<int>(out.hops.size()), hopSamples, out.sampleRateHz, ticks, periodUs);
    out.zAtTick.assign(last.size(), 0.0f);
    out.faultedAtTick.assign(last.size(), 0);
    for (std::size_t k = 0; k < last.size(); ++k) {
        if (last[k] >= 0) {
            const HopCue& hop = out.hops[static_cast<std::size_t>(last[k])];
            out.zAtTick[k] = hop.state != 0 ? 1.0f : 0.0f;
            out.faultedAtTick[k] = hop.fault == 2 ? 1 : 0;
        }
    }
    return true;
}

}  // namespace sim
