// SPDX-License-Identifier: MIT
#include "earshot/testbed/pil_trial.hpp"

#include <cmath>

#include "trial_data.hpp"

namespace earshot::testbed {

UnicycleState trialStartState() {
    return UnicycleState{trial::kStartX, trial::kStartY, trial::kStartVMps, trial::kStartThetaRad};
}

float trialDtS() { return ControlPeriod(trial::kPeriodUs).seconds(); }
std::uint32_t trialSamplesPerTick() {
    return static_cast<std::uint32_t>(
        samplesArrivedBy(trial::kPeriodUs, static_cast<std::uint32_t>(trial::kSampleRateHz)));
}
const std::int16_t* trialClip() { return earshot_trial_clip; }
std::uint32_t trialClipSamples() { return static_cast<std::uint32_t>(trial::kClipSamples); }
int trialSampleRateHz() { return trial::kSampleRateHz; }
const char* trialName() { return trial::kScenarioName; }

app::LoopConfig trialLoopConfig() {
    app::LoopConfig config;
    config.period = ControlPeriod(trial::kPeriodUs);
    safety::FilterParams& p = config.filter;
    p.mode = safety::BarrierMode::Elliptical;
    p.c1 = trial::kC1;
    p.c2 = trial::kC2;
    p.aspect = trial::kAspect;
    p.nominal.k1 = trial::kK1;
    p.nominal.k2 = trial::kK2;
    p.nominal.vDesMps = trial::kVDesMps;
    p.nominal.aMax = trial::kAMax;
    p.nominal.omegaMax = trial::kOmegaMax;
    for (int i = 0; i < trial::kObstacleCount; ++i) {
        const trial::ObstacleData& o = trial::kObstacles[i];
        (void)config.obstacles.push(safety::Obstacle{Vec2f(o.x, o.y), o.radiusM, o.dBaseM});
    }
    for (int i = 0; i < trial::kWaypointCount; ++i) {
        (void)config.waypoints.push(Vec2f(trial::kWaypoints[i].x, trial::kWaypoints[i].y));
    }
    config.reachToleranceM = trial::kReachToleranceM;
    config.odometry.maxAgeUs = 2u * trial::kPeriodUs;
    return config;
}

namespace {
audio::RobustConfig robustConfig() {
    audio::RobustConfig config;
    config.sampleRateHz = trial::kSampleRateHz;
    return config;
}
}  // namespace

PilTrial::PilTrial(hal::AudioSource& audio, const hal::Clock& execClock, UnicyclePlant& plant,
                   hal::Telemetry& telemetry)
    : detector_(robustConfig()),
      audioRisk_(audio, detector_),
      plant_(plant),
      loop_(trialLoopConfig(), clock_, execClock, plant, plant, &telemetry),
      samplesPerTick_(trialSamplesPerTick()),
      periodUs_(trial::kPeriodUs),
      maxTicks_(static_cast<std::uint32_t>(trial::kMaxTicks)) {}

bool PilTrial::tick() {
    if (done_) {
        return false;
    }
    const std::uint64_t nowUs = static_cast<std::uint64_t>(ticks_) * periodUs_;
    clock_.set(nowUs);
    // Clearance of the state the loop is about to act on, against the physical radius.
    const UnicycleState& s = plant_.state();
    for (int i = 0; i < trial::kObstacleCount; ++i) {
        const trial::ObstacleData& o = trial::kObstacles[i];
        const float dx = s.x - o.x;
        const float dy = s.y - o.y;
        const float clearance = std::sqrt(dx * dx + dy * dy) - o.radiusM;
        minClearanceM_ = clearance < minClearanceM_ ? clearance : minClearanceM_;
    }
    riskOnTicks_ += risk_.z > 0.0f ? 1u : 0u;
    const app::TickOutcome outcome = loop_.tick(risk_);
    plant_.advance(nowUs + periodUs_);
    ++ticks_;
    if (outcome == app::TickOutcome::GoalReached) {
        goalReached_ = true;
        done_ = true;
    } else if (ticks_ >= maxTicks_) {
        done_ = true;
    }
    return !done_;
}

TrialSummary PilTrial::summary() const {
    TrialSummary out;
    out.ticks = ticks_;
    out.goalReached = goalReached_;
    out.minClearanceM = minClearanceM_;
    out.riskOnTicks = riskOnTicks_;
    const app::LoopFaults faults = loop_.faults();
    out.infeasibleTicks = faults.filter.infeasible;
    out.filterInvalid = faults.filter.invalid;
    out.audioOverruns = audioRisk_.faults().overruns;
    out.detectorFaults = detector_.faultCount();
    out.detectorHops = audioRisk_.hops();
    out.cueHash = detector_.cueHash();
    out.stateHash = detector_.stateHash();
    out.finalState = plant_.state();
    return out;
}

void formatTelemetry(const hal::TelemetryRecord& record, LineBuffer& line) {
    line.text("T ")
        .u32(record.tick)
        .text(" ")
        .bits(record.state.x)
        .text(" ")
        .bits(record.state.y)
        .text(" ")
        .bits(record.state.v)
        .text(" ")
        .bits(record.state.theta)
        .text(" ")
        .bits(record.risk)
        .text(" ");
    line.bits(record.u.x()).text(" ").bits(record.u.y()).text(" ").u32(record.filterStatus);
    line.text(" ").i32(record.waypointIndex).text(" x=").fixed(record.state.x, 4).text(" y=").fixed(record.state.y, 4);
}

void formatSummary(const TrialSummary& s, LineBuffer& line) {
    line.text("TRIAL ")
        .text(trialName())
        .text(" ticks=")
        .u32(s.ticks)
        .text(" goal=")
        .u32(s.goalReached ? 1u : 0u)
        .text(" min_clearance_m=")
        .fixed(s.minClearanceM, 4)
        .text(" risk_on_ticks=")
        .u32(s.riskOnTicks)
        .text(" infeasible_ticks=")
        .u32(s.infeasibleTicks)
        .text(" filter_invalid=")
        .u32(s.filterInvalid)
        .text(" audio_overruns=")
        .u32(s.audioOverruns)
        .text(" detector_faults=")
        .u32(s.detectorFaults)
        .text(" hops=")
        .u32(s.detectorHops)
        .text(" cue_hash=")
        .hex32(s.cueHash)
        .text(" state_hash=")
        .hex32(s.stateHash)
        .text(" final=")
        .bits(s.finalState.x)
        .text(",")
        .bits(s.finalState.y)
        .text(" pass=")
        .u32(s.passed() ? 1u : 0u);
}

}  // namespace earshot::testbed
