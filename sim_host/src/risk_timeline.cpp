// SPDX-License-Identifier: MIT
#include "sim/risk_timeline.hpp"

#include <cmath>

#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "sim/recording.hpp"
#include "sim/jackhammer_synth.hpp"

namespace sim {

const char* detectorName(DetectorKind kind) { return kind == DetectorKind::Paper ? "paper" : "robust"; }

std::vector<float> zPerTick(const std::vector<std::uint8_t>& hopStates, int hopSamples, int sampleRateHz,
                            int ticks, std::uint32_t periodUs) {
    std::vector<float> z(static_cast<std::size_t>(ticks) + 1, 0.0f);
    for (int k = 0; k <= ticks; ++k) {
        // Same integer arithmetic as TimelineAudioSource: samples arrived by the tick.
        const std::uint64_t tickUs = static_cast<std::uint64_t>(k) * periodUs;
        const std::uint64_t arrived = tickUs * static_cast<std::uint64_t>(sampleRateHz) / 1000000u;
        const std::uint64_t hopsDone = arrived / static_cast<std::uint64_t>(hopSamples);
        if (hopsDone == 0) {
            continue;
        }
        const std::size_t last = static_cast<std::size_t>(hopsDone - 1);
        const std::size_t idx = last < hopStates.size() ? last : hopStates.size() - 1;
        z[static_cast<std::size_t>(k)] = hopStates.empty() ? 0.0f : (hopStates[idx] != 0 ? 1.0f : 0.0f);
    }
    return z;
}

namespace {

template <class Detector>
void analyse(Detector& detector, const std::vector<std::int16_t>& samples, RiskTimeline& out,
             std::vector<std::uint8_t>& states) {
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
        states.push_back(hop.state);
    };
    detector.process(samples.data(), static_cast<int>(samples.size()), sink);
    out.detectorFaults = detector.faultCount();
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
    std::vector<std::uint8_t> states;
    int hopSamples = 0;
    if (detectorKind == DetectorKind::Paper) {
        earshot::audio::DetectorConfig config;
        config.sampleRateHz = out.sampleRateHz;
        earshot::audio::PaperDetector detector(config);
        if (!detector.valid()) {
            error = "paper detector: unsupported sample rate " + std::to_string(out.sampleRateHz) + " Hz";
            return false;
        }
        analyse(detector, out.samples, out, states);
        hopSamples = detector.hopSamples();
    } else {
        earshot::audio::RobustConfig config;
        config.sampleRateHz = out.sampleRateHz;
        earshot::audio::RobustDetector detector(config);
        if (!detector.valid()) {
            error = "robust detector: unsupported sample rate " + std::to_string(out.sampleRateHz) + " Hz";
            return false;
        }
        analyse(detector, out.samples, out, states);
        hopSamples = detector.hopSamples();
    }
    out.zAtTick = zPerTick(states, hopSamples, out.sampleRateHz, ticks, periodUs);
    return true;
}

}  // namespace sim
