// SPDX-License-Identifier: MIT
#include "hal_dds/node.hpp"

#include <dds/dds.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>

#include "earshot/app/audio_risk.hpp"
#include "earshot/audio/paper_detector.hpp"
#include "earshot/audio/robust_detector.hpp"
#include "hal_dds/held_odometry.hpp"
#include "hal_dds/ros_convert.hpp"
#include "hal_dds/ros_types.hpp"
#include "hal_host/clocks.hpp"
#if EARSHOT_HAVE_ALSA
#include "hal/host/alsa_capture.hpp"
#endif

namespace hal::dds {
namespace {

constexpr std::uint32_t kBinUs = 10;
constexpr std::size_t kBins = 10000;  // 10 us .. 100 ms, the last bin open-ended

std::uint64_t monotonicUs() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<std::uint64_t>(t.tv_sec) * 1000000u + static_cast<std::uint64_t>(t.tv_nsec) / 1000u;
}

std::uint64_t wallNs() {
    timespec t{};
    clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<std::uint64_t>(t.tv_sec) * 1000000000u + static_cast<std::uint64_t>(t.tv_nsec);
}

void addToHistogram(std::vector<std::uint32_t>& hist, std::uint32_t& max, std::uint64_t valueUs) {
    const std::uint32_t v = valueUs > 0xffffffffu ? 0xffffffffu : static_cast<std::uint32_t>(valueUs);
    const std::size_t bin = std::min<std::size_t>(v / kBinUs, kBins - 1);
    ++hist[bin];
    max = std::max(max, v);
}

/// The upper edge of the bin holding quantile q (the figure is "at most this").
std::uint32_t quantileUs(const std::vector<std::uint32_t>& hist, double q, std::uint32_t max) {
    std::uint64_t total = 0;
    for (const std::uint32_t c : hist) total += c;
    if (total == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < hist.size(); ++i) {
        seen += hist[i];
        if (seen >= rank) return std::min(static_cast<std::uint32_t>((i + 1) * kBinUs), max);
    }
    return max;
}

dds_qos_t* makeQos(const TopicQos& q) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(
        qos, q.reliability == Reliability::Reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
        DDS_MSECS(100));
    dds_qset_durability(
        qos, q.durability == Durability::Volatile ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
    return qos;
}

struct ScanInfo {
    std::uint64_t receivedUs = 0;
    bool ok = false;
};

}  // namespace

/// Odometry port: the newest Odometry the listener converted; a sample the loop has already
/// used is carried forward under the last command (HeldOdometry).
class Node::OdomPort final : public hal::OdometrySource {
public:
    OdomPort(float periodS, const ActuatorCommand& lastCommand) : held_(periodS), lastCommand_(lastCommand) {}
    [[nodiscard]] Status read(OdomSample& out) override {
        OdomSample sample;
        if (!latest.tryTake(sample)) return Status::NotReady;
        out = held_.update(sample, lastCommand_);
        return out.valid ? Status::Ok : Status::Invalid;
    }
    Latest<OdomSample> latest;

private:
    HeldOdometry held_;
    const ActuatorCommand& lastCommand_;
};

/// Command port: the newest cmd_vel_in the listener converted.
class Node::CommandPort final : public hal::CommandSource {
public:
    [[nodiscard]] Status read(VelocityCommand& out) override {
        if (!latest.tryTake(out)) return Status::NotReady;
        return out.valid ? Status::Ok : Status::Invalid;
    }
    Latest<VelocityCommand> latest;
};

/// Actuator port: the command goes to the publisher thread's outbox (written by the loop).
class Node::ActuatorPort final : public hal::ActuatorSink {
public:
    [[nodiscard]] Status write(const ActuatorCommand& command) override {
        last = command;
        return Status::Ok;  // handed to the publisher by the loop thread after the tick
    }
    ActuatorCommand last{};
};

struct Node::Dds {
    dds_entity_t participant = 0;
    dds_entity_t cmdVelInReader = 0, odomReader = 0, scanReader = 0;
    dds_entity_t cmdVelWriter = 0, riskWriter = 0, diagnosticsWriter = 0;
    std::atomic<std::uint64_t> odomReceived{0}, odomRejected{0}, cmdReceived{0}, cmdRejected{0}, cmdIgnored{0},
        scansReceived{0}, scansMalformed{0}, published{0}, writeErrors{0};
    Latest<ScanInfo> scan;
    // Listener scratch (each used by its own reader's listener only).
    nav_msgs_msg_dds__Odometry_ odom{};
    geometry_msgs_msg_dds__Twist_ twist{};
    geometry_msgs_msg_dds__TwistStamped_ twistStamped{};
    sensor_msgs_msg_dds__LaserScan_ laser{};

    ~Dds() {
        if (participant > 0) (void)dds_delete(participant);  // stops the listeners first
        dds_sample_free(&odom, &nav_msgs_msg_dds__Odometry__desc, DDS_FREE_CONTENTS);
        dds_sample_free(&laser, &sensor_msgs_msg_dds__LaserScan__desc, DDS_FREE_CONTENTS);
        dds_sample_free(&twistStamped, &geometry_msgs_msg_dds__TwistStamped__desc, DDS_FREE_CONTENTS);
    }
};

struct Node::Audio {
#if EARSHOT_HAVE_ALSA
    hal::host::AlsaCapture capture;
#endif
    std::unique_ptr<earshot::audio::RobustDetector> robust;
    std::unique_ptr<earshot::audio::PaperDetector> paper;
    std::unique_ptr<earshot::app::AudioRisk<earshot::audio::RobustDetector>> robustRisk;
    std::unique_ptr<earshot::app::AudioRisk<earshot::audio::PaperDetector>> paperRisk;

    earshot::app::RiskSample update() { return robustRisk ? robustRisk->update() : paperRisk->update(); }
};

void Node::onOdom(std::int32_t reader, void* arg) {
    Node& n = *static_cast<Node*>(arg);
    Dds& d = *n.dds_;
    void* samples[1] = {&d.odom};
    dds_sample_info_t info{};
    while (dds_take(reader, samples, &info, 1, 1) > 0) {
        if (!info.valid_data) continue;
        d.odomReceived.fetch_add(1, std::memory_order_relaxed);
        OdomSample s;
        bool ok = odomSampleFromRos(d.odom, monotonicUs(), s);
        const char* frame = d.odom.header.frame_id != nullptr ? d.odom.header.frame_id : "";
        const char* child = d.odom.child_frame_id != nullptr ? d.odom.child_frame_id : "";
        // The obstacles are in the odom frame: a pose in another frame is not usable.
        if ((!n.config_.odomFrame.empty() && n.config_.odomFrame != frame) ||
            (!n.config_.baseFrame.empty() && n.config_.baseFrame != child)) {
            ok = false;
            s.valid = false;
        }
        if (!ok) d.odomRejected.fetch_add(1, std::memory_order_relaxed);
        n.odomPort_->latest.put(s);
    }
}

void Node::onCommand(std::int32_t reader, void* arg) {
    Node& n = *static_cast<Node*>(arg);
    Dds& d = *n.dds_;
    const bool stamped = n.config_.cmdVelInStamped;
    void* samples[1] = {stamped ? static_cast<void*>(&d.twistStamped) : static_cast<void*>(&d.twist)};
    dds_sample_info_t info{};
    while (dds_take(reader, samples, &info, 1, 1) > 0) {
        if (!info.valid_data) continue;
        d.cmdReceived.fetch_add(1, std::memory_order_relaxed);
        VelocityCommand c;
        bool ignored = false;
        if (!velocityCommandFromRos(stamped ? d.twistStamped.twist : d.twist, monotonicUs(), c, ignored)) {
            d.cmdRejected.fetch_add(1, std::memory_order_relaxed);
        }
        if (ignored) d.cmdIgnored.fetch_add(1, std::memory_order_relaxed);
        n.commandPort_->latest.put(c);
    }
}

void Node::onScan(std::int32_t reader, void* arg) {
    Node& n = *static_cast<Node*>(arg);
    Dds& d = *n.dds_;
    void* samples[1] = {&d.laser};
    dds_sample_info_t info{};
    while (dds_take(reader, samples, &info, 1, 1) > 0) {
        if (!info.valid_data) continue;
        d.scansReceived.fetch_add(1, std::memory_order_relaxed);
        const ScanCheck check = checkScan(d.laser);
        if (!check.ok) {
            d.scansMalformed.fetch_add(1, std::memory_order_relaxed);
            continue;
        }
        d.scan.put(ScanInfo{monotonicUs(), true});
    }
}

Node::Node(NodeConfig config)
    : config_(std::move(config)),
      loopConfig_(nodeLoopConfig(config_)),
      periodUs_(static_cast<std::uint32_t>(std::llround(1e6 / config_.rateHz))),
      vMax_(static_cast<float>(config_.vMaxMps)),
      vReverseMax_(static_cast<float>(config_.vReverseMaxMps)),
      jitterHist_(kBins, 0u),
      latenessHist_(kBins, 0u),
      execHist_(kBins, 0u) {}

Node::~Node() { stop(); }

void Node::setLoopThreadHook(void (*hook)(void*, std::uint64_t), void* arg) {
    hook_ = hook;
    hookArg_ = arg;
}

bool Node::openAudio(std::string& error) {
    if (config_.audio.source == AudioInput::None) return true;
#if EARSHOT_HAVE_ALSA
    audio_ = std::make_unique<Audio>();
    hal::host::AlsaCaptureConfig ac;
    ac.device = config_.audio.device;
    ac.rateHz = config_.audio.rateHz;
    ac.channels = config_.audio.channels;
    std::string why;
    if (!audio_->capture.open(ac, why)) {
        error = config_.path + ": audio.device: " + why;
        audio_.reset();
        return false;
    }
    // Ticks without a sample before the audio counts as stopped (z = 1): 0.1 s of silence.
    const int stallTicks = std::max(3, static_cast<int>(std::ceil(0.1 * config_.rateHz)));
    if (config_.audio.detector == DetectorChoice::Robust) {
        earshot::audio::RobustConfig rc;
        rc.sampleRateHz = config_.audio.rateHz;
        audio_->robust = std::make_unique<earshot::audio::RobustDetector>(rc);
        audio_->robustRisk = std::make_unique<earshot::app::AudioRisk<earshot::audio::RobustDetector>>(
            audio_->capture, *audio_->robust, stallTicks);
    } else {
        earshot::audio::DetectorConfig pc;
        pc.sampleRateHz = config_.audio.rateHz;
        audio_->paper = std::make_unique<earshot::audio::PaperDetector>(pc);
        audio_->paperRisk = std::make_unique<earshot::app::AudioRisk<earshot::audio::PaperDetector>>(
            audio_->capture, *audio_->paper, stallTicks);
    }
    return true;
#else
    error = config_.path + ": audio.source: \"alsa\" but this build has no ALSA (libasound2-dev)";
    return false;
#endif
}

bool Node::createEntities(std::string& error) {
    dds_ = std::make_unique<Dds>();
    Dds& d = *dds_;
    d.participant = dds_create_participant(static_cast<dds_domainid_t>(config_.domainId), nullptr, nullptr);
    if (d.participant < 0) {
        error = config_.path + ": node.domain_id: cannot join DDS domain " + std::to_string(config_.domainId) + " (" +
                dds_strretcode(d.participant) + ")";
        return false;
    }
    auto topicOf = [&](const TopicConfig& t, const dds_topic_descriptor_t* desc, const char* key, dds_entity_t& topic) {
        const std::string name = std::string(kRosTopicPrefix) + t.name;
        topic = dds_create_topic(d.participant, desc, name.c_str(), nullptr, nullptr);
        if (topic < 0) {
            error = config_.path + ": topics." + key + ": cannot create DDS topic '" + name + "' (" +
                    dds_strretcode(topic) + ")";
            return false;
        }
        return true;
    };
    auto reader = [&](const TopicConfig& t, const dds_topic_descriptor_t* desc, const char* key,
                      void (*callback)(dds_entity_t, void*), dds_entity_t& out) {
        if (t.name.empty()) return true;
        dds_entity_t topic = 0;
        if (!topicOf(t, desc, key, topic)) return false;
        dds_qos_t* qos = makeQos(t.qos);
        dds_listener_t* listener = dds_create_listener(this);
        dds_lset_data_available(listener, callback);
        out = dds_create_reader(d.participant, topic, qos, listener);
        dds_delete_listener(listener);
        dds_delete_qos(qos);
        if (out < 0) {
            error = config_.path + ": qos." + key + ": cannot create the reader (" + dds_strretcode(out) + ")";
            return false;
        }
        return true;
    };
    auto writer = [&](const TopicConfig& t, const dds_topic_descriptor_t* desc, const char* key, dds_entity_t& out) {
        if (t.name.empty()) return true;
        dds_entity_t topic = 0;
        if (!topicOf(t, desc, key, topic)) return false;
        dds_qos_t* qos = makeQos(t.qos);
        out = dds_create_writer(d.participant, topic, qos, nullptr);
        dds_delete_qos(qos);
        if (out < 0) {
            error = config_.path + ": qos." + key + ": cannot create the writer (" + dds_strretcode(out) + ")";
            return false;
        }
        return true;
    };
    const dds_topic_descriptor_t* twistType =
        config_.cmdVelStamped ? &geometry_msgs_msg_dds__TwistStamped__desc : &geometry_msgs_msg_dds__Twist__desc;
    const dds_topic_descriptor_t* twistInType =
        config_.cmdVelInStamped ? &geometry_msgs_msg_dds__TwistStamped__desc : &geometry_msgs_msg_dds__Twist__desc;
    return writer(config_.cmdVel, twistType, "cmd_vel", d.cmdVelWriter) &&
           writer(config_.risk, &std_msgs_msg_dds__Float32__desc, "risk", d.riskWriter) &&
           writer(config_.diagnostics, &diagnostic_msgs_msg_dds__DiagnosticArray__desc, "diagnostics",
                  d.diagnosticsWriter) &&
           reader(config_.odom, &nav_msgs_msg_dds__Odometry__desc, "odom", &Node::onOdom, d.odomReader) &&
           reader(config_.cmdVelIn, twistInType, "cmd_vel_in", &Node::onCommand, d.cmdVelInReader) &&
           reader(config_.scan, &sensor_msgs_msg_dds__LaserScan__desc, "scan", &Node::onScan, d.scanReader);
}

bool Node::start(std::string& error) {
    if (running_) return true;
    actuatorPort_ = std::make_unique<ActuatorPort>();
    odomPort_ = std::make_unique<OdomPort>(loopConfig_.period.seconds(), actuatorPort_->last);
    commandPort_ = std::make_unique<CommandPort>();
    clock_ = std::make_unique<hal::host::WallClock>();
    loop_ = std::make_unique<earshot::app::ControlLoop>(loopConfig_, *clock_, *clock_, *odomPort_, *actuatorPort_,
                                                        nullptr, commandPort_.get());
    if (!openAudio(error) || !createEntities(error)) {
        releaseEntities();
        audio_.reset();
        return false;
    }
    running_ = true;
    publisherThread_ = std::thread(&Node::publisherThread, this);
    loopThread_ = std::thread(&Node::loopThread, this);
    std::string why;
    if (config_.cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(static_cast<unsigned>(config_.cpu), &set);
        const int rc = pthread_setaffinity_np(loopThread_.native_handle(), sizeof(set), &set);
        if (rc != 0)
            why = config_.path + ": node.cpu: cannot pin the loop thread to CPU " + std::to_string(config_.cpu) + " (" +
                  std::strerror(rc) + ")";
    }
    if (why.empty() && config_.realtimePriority > 0) {
        sched_param p{};
        p.sched_priority = config_.realtimePriority;
        const int rc = pthread_setschedparam(loopThread_.native_handle(), SCHED_FIFO, &p);
        if (rc == EPERM) {
            // Not allowed (no root, CAP_SYS_NICE or rtprio limit): run, but say so; the loop's
            // jitter then depends on the machine's load.
            warning_ = config_.path + ": node.realtime_priority: SCHED_FIFO " +
                       std::to_string(config_.realtimePriority) +
                       " not permitted here; the loop runs at normal priority";
        } else if (rc != 0) {
            why = config_.path + ": node.realtime_priority: cannot run the loop at SCHED_FIFO " +
                  std::to_string(config_.realtimePriority) + " (" + std::strerror(rc) + ")";
        } else {
            realtime_ = true;
            // No page faults in the loop: everything mapped now and later stays in memory.
            if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
                warning_ = config_.path + ": node.realtime_priority: memory not locked (" + std::strerror(errno) +
                           "); page faults may delay the loop";
            }
        }
    }
    if (!why.empty()) {
        stop();
        error = why;
        return false;
    }
    return true;
}

void Node::stop() {
    if (running_.exchange(false)) {
        outboxReady_.notify_all();
        if (loopThread_.joinable()) loopThread_.join();
        if (publisherThread_.joinable()) publisherThread_.join();
        const std::lock_guard<std::mutex> lock(statusMutex_);
        status_.timing = timingSummary();  // the loop thread has ended: its histograms are still
    }
    if (dds_) {
        // A drive without its own cmd_vel timeout keeps the last command: leave it a stop.
        if (dds_->cmdVelWriter > 0) {
            const geometry_msgs_msg_dds__Twist_ zero{};
            if (writeTwist(zero) == DDS_RETCODE_OK) {
                dds_->published.fetch_add(1, std::memory_order_relaxed);
            }
        }
        const NodeStatus last = status();  // the DDS counters, kept past the entities
        {
            const std::lock_guard<std::mutex> lock(statusMutex_);
            status_.counters = last.counters;
        }
        releaseEntities();
    }
    audio_.reset();
}

std::int32_t Node::writeTwist(const geometry_msgs_msg_dds__Twist_& twist) {
    if (!config_.cmdVelStamped) return dds_write(dds_->cmdVelWriter, &twist);
    geometry_msgs_msg_dds__TwistStamped_ stamped{};
    (void)fillHeader(wallNs(), config_.baseFrame.c_str(), stamped.header);
    stamped.twist = twist;
    return dds_write(dds_->cmdVelWriter, &stamped);
}

void Node::releaseEntities() {
    // The listeners reach the entities through dds_: delete them (dds_delete waits for running
    // listeners and stops new ones) while dds_ still points at them, then drop the rest.
    if (dds_ && dds_->participant > 0) {
        (void)dds_delete(dds_->participant);
        dds_->participant = 0;
    }
    dds_.reset();
}

void Node::noteTiming(std::uint64_t startUs, std::uint64_t deadlineUs, std::uint64_t endUs) {
    if (lastStartUs_ != 0) {
        const std::uint64_t period = startUs - lastStartUs_;
        const std::uint64_t jitter = period > periodUs_ ? period - periodUs_ : periodUs_ - period;
        addToHistogram(jitterHist_, jitterMax_, jitter);
        periodSumUs_ += static_cast<double>(period);
        ++periods_;
    }
    lastStartUs_ = startUs;
    addToHistogram(latenessHist_, latenessMax_, startUs > deadlineUs ? startUs - deadlineUs : 0u);
    addToHistogram(execHist_, execMax_, endUs - startUs);
}

NodeTiming Node::timingSummary() const {
    NodeTiming t;
    t.periods = periods_;
    t.periodMeanUs = periods_ > 0 ? periodSumUs_ / static_cast<double>(periods_) : 0.0;
    t.jitterP50Us = quantileUs(jitterHist_, 0.50, jitterMax_);
    t.jitterP99Us = quantileUs(jitterHist_, 0.99, jitterMax_);
    t.jitterMaxUs = jitterMax_;
    t.latenessP99Us = quantileUs(latenessHist_, 0.99, latenessMax_);
    t.latenessMaxUs = latenessMax_;
    t.execP50Us = quantileUs(execHist_, 0.50, execMax_);
    t.execP99Us = quantileUs(execHist_, 0.99, execMax_);
    t.execMaxUs = execMax_;
    t.overruns = overruns_;
    return t;
}

void Node::loopThread() {
    std::uint64_t deadline = monotonicUs();
    std::uint64_t ticks = 0;
    const std::uint64_t scanTimeoutUs = static_cast<std::uint64_t>(std::llround(config_.scanTimeoutS * 1e6));
    while (running_.load(std::memory_order_relaxed)) {
        deadline += periodUs_;
        const timespec wake{static_cast<time_t>(deadline / 1000000u), static_cast<long>((deadline % 1000000u) * 1000u)};
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {}
        const std::uint64_t start = monotonicUs();
        const earshot::app::RiskSample risk =
            audio_ ? audio_->update() : earshot::app::RiskSample{config_.audio.fixedRisk, false};
        const earshot::app::TickOutcome outcome = loop_->tick(risk);
        ++ticks;
        const std::uint64_t end = monotonicUs();  // the tick itself: the hand-over below wakes a thread
        noteTiming(start, deadline, end);
        // Hand the command over without waiting: if the publisher holds the outbox at this moment
        // (copying the previous command), this tick's command is not published (counted); the
        // drive holds the last one for one more period. An untaken command is simply replaced.
        {
            std::unique_lock<std::mutex> lock(outboxMutex_, std::try_to_lock);
            if (lock.owns_lock()) {
                outbox_ = Outbox{actuatorPort_->last, loop_->lastRisk(), ticks};
                outboxFresh_ = true;
                lock.unlock();
                outboxReady_.notify_one();
            } else {
                publishSkipped_.fetch_add(1, std::memory_order_relaxed);
            }
        }
        if (start > deadline + periodUs_) {
            ++overruns_;
            deadline = start;  // re-anchor: no burst of catch-up ticks
        }
        {
            std::unique_lock<std::mutex> lock(statusMutex_, std::try_to_lock);
            if (lock.owns_lock()) {
                NodeStatus& s = status_;
                s.counters.ticks = ticks;
                s.faults = loop_->faults();
                s.lastCommand = actuatorPort_->last;
                s.lastOutcome = outcome;
                s.risk = loop_->lastRisk();
                ScanInfo scan;
                s.scanStale = !config_.scan.name.empty() &&
                              (!dds_->scan.tryTake(scan) || start - scan.receivedUs > scanTimeoutUs);
#if EARSHOT_HAVE_ALSA
                if (audio_) {
                    s.audioOverruns = audio_->capture.overruns();
                    s.audioMissingSamples = audio_->capture.missingSamples();
                }
#endif
                if (ticks % 25 == 0) s.timing = timingSummary();  // 30,000 bins read: not every tick
            }
        }
        if (hook_ != nullptr) hook_(hookArg_, ticks);
    }
}

void Node::publisherThread() {
    Dds& d = *dds_;
    const auto diagnosticsPeriod =
        std::chrono::microseconds(static_cast<std::int64_t>(1e6 / config_.diagnosticsRateHz));
    auto nextDiagnostics = std::chrono::steady_clock::now() + diagnosticsPeriod;
    std::vector<std::string> keys, values;
    std::vector<diagnostic_msgs_msg_dds__KeyValue_> pairs;
    while (true) {
        Outbox out;
        {
            std::unique_lock<std::mutex> lock(outboxMutex_);
            outboxReady_.wait_for(lock, std::chrono::milliseconds(100),
                                  [this] { return outboxFresh_ || !running_.load(); });
            if (!running_.load()) return;
            if (!outboxFresh_) continue;
            out = outbox_;
            outboxFresh_ = false;
        }
        geometry_msgs_msg_dds__Twist_ twist{};
        // The filter may end a braking tick a hair below zero (v + a dt): a robot that may not
        // reverse is told to stop instead; nor is it ever sent faster than v_max.
        const float v = std::clamp(out.command.velocityMps, -vReverseMax_, vMax_);
        twistFromCommand(v, out.command.omegaRadps, twist);
        if (d.cmdVelWriter > 0) {
            if (writeTwist(twist) < 0) {
                d.writeErrors.fetch_add(1, std::memory_order_relaxed);
            } else {
                d.published.fetch_add(1, std::memory_order_relaxed);
            }
        }
        if (d.riskWriter > 0) {
            std_msgs_msg_dds__Float32_ risk{out.risk};
            if (dds_write(d.riskWriter, &risk) < 0) d.writeErrors.fetch_add(1, std::memory_order_relaxed);
        }
        if (d.diagnosticsWriter > 0 && std::chrono::steady_clock::now() >= nextDiagnostics) {
            nextDiagnostics += diagnosticsPeriod;
            const NodeStatus s = status();
            const auto& f = s.faults;
            const auto& c = s.counters;
            keys = {"ticks",
                    "odom_received",
                    "odom_rejected",
                    "odom_not_ready",
                    "odom_stale",
                    "odom_invalid",
                    "odom_implausible",
                    "odom_error",
                    "cmd_vel_received",
                    "cmd_vel_rejected",
                    "cmd_vel_ignored_components",
                    "cmd_vel_not_ready",
                    "cmd_vel_stale",
                    "cmd_vel_invalid",
                    "cmd_vel_clamped",
                    "cmd_vel_error",
                    "scans_received",
                    "scans_malformed",
                    "scan_stale",
                    "filter_infeasible",
                    "filter_invalid",
                    "obstacles_dropped",
                    "risk",
                    "risk_invalid",
                    "audio_faulted_ticks",
                    "audio_overruns",
                    "audio_missing_samples",
                    "commands_published",
                    "publish_skipped",
                    "write_errors",
                    "period_jitter_p99_us",
                    "exec_p99_us",
                    "overruns"};
            values = {std::to_string(c.ticks),
                      std::to_string(c.odomReceived),
                      std::to_string(c.odomRejected),
                      std::to_string(f.odometry.notReady),
                      std::to_string(f.odometry.stale),
                      std::to_string(f.odometry.invalid),
                      std::to_string(f.odometry.implausible),
                      std::to_string(f.odometry.error),
                      std::to_string(c.cmdReceived),
                      std::to_string(c.cmdRejected),
                      std::to_string(c.cmdIgnoredComponents),
                      std::to_string(f.command.notReady),
                      std::to_string(f.command.stale),
                      std::to_string(f.command.invalid),
                      std::to_string(f.command.clamped),
                      std::to_string(f.command.error),
                      std::to_string(c.scansReceived),
                      std::to_string(c.scansMalformed),
                      s.scanStale ? "true" : "false",
                      std::to_string(f.filter.infeasible),
                      std::to_string(f.filter.invalid),
                      std::to_string(f.filter.obstaclesDropped),
                      std::to_string(s.risk),
                      std::to_string(f.risk.riskInvalid),
                      std::to_string(f.risk.audioFault),
                      std::to_string(s.audioOverruns),
                      std::to_string(s.audioMissingSamples),
                      std::to_string(c.commandsPublished),
                      std::to_string(c.publishSkipped),
                      std::to_string(c.writeErrors),
                      std::to_string(s.timing.jitterP99Us),
                      std::to_string(s.timing.execP99Us),
                      std::to_string(s.timing.overruns)};
            pairs.resize(keys.size());
            for (std::size_t i = 0; i < keys.size(); ++i) {
                pairs[i].key = keys[i].data();
                pairs[i].value = values[i].data();
            }
            const bool braking = s.lastOutcome != earshot::app::TickOutcome::Filtered;
            std::string name = "earshot: safety filter";
            std::string message = braking       ? "braking: an input is missing or stale"
                                  : s.scanStale ? "filtering; the scan is stale or malformed"
                                                : "filtering";
            std::string hardware = "earshot-node";
            diagnostic_msgs_msg_dds__DiagnosticStatus_ status{};
            status.level = braking || s.scanStale ? diagnostic_level::kWarn : diagnostic_level::kOk;
            status.name = name.data();
            status.message = message.data();
            status.hardware_id = hardware.data();
            status.values._length = static_cast<std::uint32_t>(pairs.size());
            status.values._maximum = status.values._length;
            status.values._buffer = pairs.data();
            status.values._release = false;
            diagnostic_msgs_msg_dds__DiagnosticArray_ array{};
            std::string frame = config_.baseFrame;
            (void)fillHeader(wallNs(), frame.c_str(), array.header);
            array.status._length = 1;
            array.status._maximum = 1;
            array.status._buffer = &status;
            array.status._release = false;
            if (dds_write(d.diagnosticsWriter, &array) < 0) d.writeErrors.fetch_add(1, std::memory_order_relaxed);
        }
    }
}

NodeStatus Node::status() const {
    NodeStatus s;
    {
        const std::lock_guard<std::mutex> lock(statusMutex_);
        s = status_;
    }
    if (dds_) {
        const Dds& d = *dds_;
        s.counters.odomReceived = d.odomReceived.load();
        s.counters.odomRejected = d.odomRejected.load();
        s.counters.cmdReceived = d.cmdReceived.load();
        s.counters.cmdRejected = d.cmdRejected.load();
        s.counters.cmdIgnoredComponents = d.cmdIgnored.load();
        s.counters.scansReceived = d.scansReceived.load();
        s.counters.scansMalformed = d.scansMalformed.load();
        s.counters.commandsPublished = d.published.load();
        s.counters.writeErrors = d.writeErrors.load();
    }
    s.counters.publishSkipped = publishSkipped_.load();
    return s;  // after stop(): the counters kept by stop()
}

}  // namespace hal::dds
