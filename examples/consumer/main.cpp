// SPDX-License-Identifier: MIT
// A program built against the installed earshot package (docs/install.md), the same source for
// the host and for a Cortex-M firmware. It checks two things and exits 0 only if both hold:
//  1. earshot::core: one SafetyFilter step with one obstacle ahead. The nominal command would
//     violate the obstacle's barrier condition; the filtered one must satisfy it and be finite.
//  2. earshot::app: a ControlLoop drives a unicycle (integrated here) around the obstacle to the
//     goal; every command must be finite and the robot must never touch the obstacle.
// No heap, no exceptions: the large objects are statics (trivially destructible, so no atexit).
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "earshot/app/control_loop.hpp"
#include "earshot/math/trig.hpp"
#include "earshot/safety/safety_filter.hpp"
#include "report.hpp"

namespace {

using earshot::Vec2f;

constexpr float kRadiusM = 0.5f;
constexpr float kRowTolerance = 1e-4f;  // the QP's feasibility tolerance is far below this
constexpr std::uint32_t kMaxTicks = 300;

Vec2f obstacleCenter() { return Vec2f(2.0f, 0.1f); }
Vec2f goal() { return Vec2f(4.0f, 0.0f); }

bool finite(float a, float b) { return std::isfinite(a) && std::isfinite(b); }

// --- 1. One filter step --------------------------------------------------------------------
static_assert(std::is_trivially_destructible_v<earshot::safety::SafetyFilter>);
earshot::safety::SafetyFilter gFilter{[] {
    earshot::safety::FilterParams p;
    p.mode = earshot::safety::BarrierMode::Circular;
    return p;
}()};
earshot::safety::FilterOutputs gOutputs;

bool filterOneCommand(consumer::Summary& s) {
    earshot::safety::World world;
    (void)world.obstacles.push({obstacleCenter(), kRadiusM, 0.0f});
    earshot::safety::FilterInputs in;
    in.state = {1.0f, 0.0f, 0.5f, 0.0f};  // 0.5 m in front of the obstacle's edge, at 0.5 m/s
    in.goal = goal();
    gFilter.step(world, in, gOutputs);
    if (gOutputs.status != earshot::safety::FilterStatus::Ok || gOutputs.barriers.size() != 1) {
        s.failure = "the filter did not solve the step";
        return false;
    }
    const earshot::safety::BarrierReport& row = gOutputs.barriers[0];
    s.accelMps2 = gOutputs.u.x();
    s.omegaRadps = gOutputs.u.y();
    s.slackM = row.lgH2.dot(gOutputs.u) - row.rhs;
    s.nominalSlackM = row.lgH2.dot(gOutputs.uNom) - row.rhs;
    if (!finite(s.accelMps2, s.omegaRadps) || !std::isfinite(s.slackM)) {
        s.failure = "the filtered command is not finite";
        return false;
    }
    if (!(row.h1 >= 0.0f) || !(s.slackM >= -kRowTolerance)) {
        s.failure = "the filtered command violates the barrier condition";
        return false;
    }
    if (!(s.nominalSlackM < 0.0f)) {
        s.failure = "the nominal command was already safe: the check would prove nothing";
        return false;
    }
    return true;
}

// --- 2. A closed loop through the HAL ports ------------------------------------------------
class TickClock final : public hal::Clock {
public:
    [[nodiscard]] std::uint64_t nowUs() const override { return nowUs_; }
    std::uint64_t nowUs_ = 0;
};

/// The robot: Euler-integrates the last command over each period; reports its state as odometry.
class Unicycle final : public hal::OdometrySource, public hal::ActuatorSink {
public:
    explicit Unicycle(const TickClock& clock) : clock_(clock) {}
    [[nodiscard]] hal::Status read(hal::OdomSample& out) override {
        out.state = state_;
        out.timestampUs = clock_.nowUs();
        out.valid = true;
        return hal::Status::Ok;
    }
    [[nodiscard]] hal::Status write(const hal::ActuatorCommand& command) override {
        command_ = command;
        return hal::Status::Ok;
    }
    void advance(float dtS) {
        const earshot::math::SinCos sc = earshot::math::sinCos(state_.theta);
        state_.x += state_.v * sc.cos * dtS;
        state_.y += state_.v * sc.sin * dtS;
        state_.v += command_.accelMps2 * dtS;
        state_.theta += command_.omegaRadps * dtS;
    }
    [[nodiscard]] const earshot::UnicycleState& state() const { return state_; }
    [[nodiscard]] const hal::ActuatorCommand& command() const { return command_; }

private:
    const TickClock& clock_;
    earshot::UnicycleState state_{};
    hal::ActuatorCommand command_{};
};

earshot::app::LoopConfig loopConfig() {
    earshot::app::LoopConfig c;
    c.filter.mode = earshot::safety::BarrierMode::Circular;
    (void)c.obstacles.push({obstacleCenter(), kRadiusM, 0.0f});
    (void)c.waypoints.push(goal());
    // The paper's filter alone stops in front of an obstacle straight ahead (a CBF deadlock);
    // the loop plans a route around it and the filter keeps the robot safe along it.
    c.planRoutes = true;
    return c;
}

static_assert(std::is_trivially_destructible_v<earshot::app::ControlLoop>);
TickClock gClock;
Unicycle gRobot{gClock};
earshot::app::ControlLoop gLoop{loopConfig(), gClock, gClock, gRobot, gRobot, nullptr};

bool driveToGoal(consumer::Summary& s) {
    const earshot::ControlPeriod period{};
    s.minClearanceM = (gRobot.state().position() - obstacleCenter()).norm() - kRadiusM;
    for (std::uint32_t tick = 1; tick <= kMaxTicks; ++tick) {
        const earshot::app::TickOutcome outcome = gLoop.tick(earshot::app::RiskSample{});
        if (!finite(gRobot.command().accelMps2, gRobot.command().omegaRadps)) {
            s.failure = "the loop wrote a non-finite command";
            return false;
        }
        if (outcome == earshot::app::TickOutcome::GoalReached) {
            s.ticks = tick;
            return true;
        }
        gRobot.advance(period.seconds());
        gClock.nowUs_ += period.us();
        const float clearanceM = (gRobot.state().position() - obstacleCenter()).norm() - kRadiusM;
        s.minClearanceM = clearanceM < s.minClearanceM ? clearanceM : s.minClearanceM;
        if (!(clearanceM > 0.0f)) {
            s.failure = "the loop drove the robot into the obstacle";
            return false;
        }
    }
    s.failure = "the loop did not reach the goal";
    return false;
}

}  // namespace

int main() {
    consumer::Summary summary;
    summary.ok = filterOneCommand(summary) && driveToGoal(summary);
    consumer::report(summary);
    return summary.ok ? 0 : 1;
}
