// SPDX-License-Identifier: MIT
// Odometry slower than the loop, on a velocity-controlled drive (what earshot-node commands):
// without carrying a held sample forward, the output v + a dt restarts from the same old v
// every tick and braking does not add up; with HeldOdometry the robot stays out. The plant is
// a double-precision unicycle that follows the commanded speed and yaw rate.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "earshot/app/control_loop.hpp"
#include "hal_dds/held_odometry.hpp"
#include "hal_dds/node_config.hpp"

namespace {

namespace app = earshot::app;

struct Clock final : hal::Clock {
    [[nodiscard]] std::uint64_t nowUs() const override { return us; }
    std::uint64_t us = 1000000;
};

struct Plant {
    double x = 0, y = 0, theta = 0, v = 0;
    void follow(const hal::ActuatorCommand& c, double dt) {  // the drive reaches the command at once
        v = c.velocityMps;
        for (int i = 0; i < 100; ++i) {
            theta += c.omegaRadps * dt / 100;
            x += v * std::cos(theta) * dt / 100;
            y += v * std::sin(theta) * dt / 100;
        }
    }
};

/// Odometry measured every `every` ticks; between samples the last one is what arrives.
struct SlowOdometry final : hal::OdometrySource {
    SlowOdometry(const Plant& p, const Clock& c, int everyTicks, bool carry, const hal::ActuatorCommand& command,
                 float dt)
        : plant(p), clock(c), every(everyTicks), hold(carry), last(command), held(dt) {}
    [[nodiscard]] hal::Status read(hal::OdomSample& out) override {
        if (tick++ % every == 0) {
            sample =
                hal::OdomSample{earshot::UnicycleState{static_cast<float>(plant.x), static_cast<float>(plant.y),
                                                       static_cast<float>(plant.v), static_cast<float>(plant.theta)},
                                clock.us, true};
        }
        out = hold ? held.update(sample, last) : sample;
        return hal::Status::Ok;
    }
    const Plant& plant;
    const Clock& clock;
    int every;
    bool hold;
    const hal::ActuatorCommand& last;
    hal::dds::HeldOdometry held;
    hal::OdomSample sample{};
    int tick = 0;
};

struct Planner final : hal::CommandSource {
    [[nodiscard]] hal::Status read(hal::VelocityCommand& out) override {
        out = hal::VelocityCommand{2.0f, 0.0f, clock->us, true};  // straight at the obstacle
        return hal::Status::Ok;
    }
    const Clock* clock = nullptr;
};

struct Sink final : hal::ActuatorSink {
    [[nodiscard]] hal::Status write(const hal::ActuatorCommand& c) override {
        last = c;
        return hal::Status::Ok;
    }
    hal::ActuatorCommand last{};
};

/// Closest approach to the site's obstacle (centre (2, 0), r 0.5) from x = -3.
double closest(const std::string& controller, int every, bool hold, double startX = -3.0, double startV = 0.0) {
    hal::dds::NodeConfig config;
    std::string error;
    const std::string text = "[node]\nsite = \"site.toml\"\ncontroller = \"" + controller +
                             "\"\n[inputs]\nv_max_mps = 2.0\nodom_timeout_s = 0.2\n";
    REQUIRE_MESSAGE(hal::dds::parseNodeConfig(text, std::string(EARSHOT_DDS_TEST_DATA) + "/node.toml", config, error),
                    error);
    const app::LoopConfig loopConfig = hal::dds::nodeLoopConfig(config);
    const double dt = loopConfig.period.seconds();
    Clock clock;
    Plant plant;
    plant.x = startX;
    plant.y = 0.02;
    plant.v = startV;
    Sink sink;
    SlowOdometry odom(plant, clock, every, hold, sink.last, static_cast<float>(dt));
    Planner planner;
    planner.clock = &clock;
    app::ControlLoop loop(loopConfig, clock, clock, odom, sink, nullptr, &planner);
    double minClearance = 1e9;
    for (int k = 0; k < 400; ++k) {
        (void)loop.tick(app::RiskSample{});
        plant.follow(sink.last, dt);
        clock.us += loopConfig.period.us();
        minClearance = std::min(minClearance, std::hypot(plant.x - 2.0, plant.y) - 0.5);
    }
    return minClearance;
}

}  // namespace

TEST_CASE("slow odometry on a velocity drive: held samples carried forward keep the robot out") {
    // At 2 m/s toward the obstacle from 1.0 to 2.0 m before its edge, odometry every 1 to 10 ticks.
    for (const char* controller : {"circular", "elliptical", "circular-plus", "elliptical-plus"}) {
        for (const double startX : {-1.0, -0.5, 0.0}) {
            const double everyTick = closest(controller, 1, true, startX, 2.0);
            for (const int every : {3, 5, 10}) {
                CAPTURE(controller);
                CAPTURE(startX);
                CAPTURE(every);
                const double held = closest(controller, every, true, startX, 2.0);
                CHECK(held >= 0.0);
                CHECK(held == doctest::Approx(everyTick).epsilon(0.01));  // as good as fresh odometry
            }
        }
    }
}

TEST_CASE("slow odometry on a velocity drive: without carrying samples forward the robot hits the obstacle") {
    // The negative control: the same loop fed the held sample as it is.
    for (const char* controller : {"circular", "elliptical", "circular-plus", "elliptical-plus"}) {
        CAPTURE(controller);
        CHECK(closest(controller, 5, false, -0.5, 2.0) < -0.3);
    }
}
