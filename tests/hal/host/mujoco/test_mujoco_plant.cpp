// SPDX-License-Identifier: MIT
// The MuJoCo plant against independent oracles: the wheel kinematics (the chassis moves as its
// measured wheel speeds say, on a floor with grip), the drive model's first-order response, the
// friction bound on braking (a sliding robot cannot stop in less than v^2 / (2 mu g)), the
// configuration-space contact distances of obstacles and walls, and the ideal unicycle.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hal_host/clocks.hpp"
#include "hal_host/diff_drive.hpp"
#include "hal_host/mujoco_plant.hpp"
#include "hal_host/unicycle_flow.hpp"

namespace {

using hal::host::MujocoObstacle;
using hal::host::MujocoPlant;
using hal::host::MujocoRobotParams;
using hal::host::MujocoWall;
using hal::host::PlantState;

constexpr double kTick = 0.1;
constexpr double kGravity = 9.81;

struct Rig {
    hal::host::SimClock clock;
    std::unique_ptr<MujocoPlant> plant;
    std::string error;

    Rig(const MujocoRobotParams& params, const hal::host::DriveImperfections& drive, const PlantState& start,
        const std::vector<MujocoObstacle>& obstacles = {}, const std::vector<MujocoWall>& walls = {}) {
        plant = MujocoPlant::create(params, drive, start, obstacles, walls, clock, 20, error);
        REQUIRE_MESSAGE(plant != nullptr, error);
    }

    void command(double v, double omega) {
        hal::ActuatorCommand c;
        c.velocityMps = static_cast<float>(v);
        c.omegaRadps = static_cast<float>(omega);
        REQUIRE(plant->write(c) == hal::Status::Ok);
    }

    /// Runs `seconds` in control ticks, calling perTick(t) after each.
    template <class F>
    void run(double seconds, F&& perTick) {
        const int ticks = static_cast<int>(std::lround(seconds / kTick));
        for (int k = 1; k <= ticks; ++k) {
            plant->advance(kTick, [](double, const PlantState&, double) {});
            clock.advance(100000);
            perTick(k * kTick);
        }
    }
    void run(double seconds) {
        run(seconds, [](double) {});
    }
};

/// A temporary directory removed with everything in it when the test ends.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::string pattern = (std::filesystem::temp_directory_path() / "earshot-mujoco-XXXXXX").string();
        REQUIRE(mkdtemp(pattern.data()) != nullptr);
        path = pattern;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string write(const std::string& name, const std::string& text) const {
        const std::filesystem::path file = path / name;
        std::ofstream(file) << text;
        return file.string();
    }
};

}  // namespace

TEST_CASE("the wheels settle to the commanded speeds and the chassis moves as they roll") {
    const MujocoRobotParams params;
    const hal::host::DiffDriveGeometry& g = params.geometry;
    struct Case {
        double v;
        double omega;
    };
    for (const Case c : {Case{0.5, 0.0}, Case{0.6, 0.4}, Case{0.3, -0.8}, Case{0.0, 0.6}, Case{-0.4, 0.3}}) {
        Rig rig(params, {}, PlantState{});
        rig.command(c.v, c.omega);
        CAPTURE(c.v);
        CAPTURE(c.omega);
        const hal::host::WheelSpeeds target = hal::host::wheelSpeedsFor(c.v, c.omega, g);
        // The actuator and the robot's inertia: kv (2 / r^2) / m = 1 / 4.8 ms at the defaults,
        // so 0.3 s is many time constants (and the torque limit allows 10 m/s^2).
        rig.run(0.3);
        for (int k = 0; k < 20; ++k) {
            rig.run(0.1);
            const hal::host::WheelSpeeds w = rig.plant->wheelSpeeds();
            const double tolerance = 0.02 * std::max(std::fabs(target.leftRadps), std::fabs(target.rightRadps));
            CHECK(std::fabs(w.leftRadps - target.leftRadps) <= tolerance);
            CHECK(std::fabs(w.rightRadps - target.rightRadps) <= tolerance);
            // The chassis from the measured wheel speeds: no slip on a flat floor at this speed.
            double v = 0.0;
            double omega = 0.0;
            hal::host::bodyVelocityFor(w, g, v, omega);
            CHECK(std::fabs(rig.plant->state().v - v) < 0.01);
            CHECK(std::fabs(rig.plant->yawRateRadps() - omega) < 0.02);
        }
        CHECK(rig.plant->physicsWarnings() == 0);
    }
}

TEST_CASE("with a 0.1 s drive lag the chassis speed follows the drive and the wheel servo in series") {
    // Oracle: the drive's lag T1 = 0.1 s in series with the wheel servo on a gripping floor,
    // (m + 2 (I_wheel + I_motor) / r^2) dv/dt = 2 kv (v_drive - v) / r^2, a first-order lag of
    // T2 = (m r^2 + 2 (I_wheel + I_motor)) / (2 kv); the step response of the two in series is
    // 1 - (T1 e^(-t/T1) - T2 e^(-t/T2)) / (T1 - T2).
    const MujocoRobotParams params;
    const double r = params.geometry.wheelRadiusM;
    const double wheelInertia = 0.5 * 0.05 * params.massKg * r * r;  // the built-in wheel: a disc of 5 % of m
    const double t1 = 0.1;
    const double t2 =
        (params.massKg * r * r + 2.0 * (wheelInertia + params.motorInertiaKgm2)) / (2.0 * params.actuatorGain);
    hal::host::DriveImperfections drive;
    drive.lagS = t1;
    Rig rig(params, drive, PlantState{});
    rig.command(0.6, 0.0);
    double worstTwoLags = 0.0;
    double worstDriveOnly = 0.0;
    double elapsed = 0.0;
    for (int k = 0; k < 10; ++k) {
        rig.plant->advance(kTick, [&](double tEnd, const PlantState& s, double) {
            const double t = elapsed + tEnd;
            const double twoLags = 0.6 * (1.0 - (t1 * std::exp(-t / t1) - t2 * std::exp(-t / t2)) / (t1 - t2));
            worstTwoLags = std::max(worstTwoLags, std::fabs(s.v - twoLags));
            worstDriveOnly = std::max(worstDriveOnly, std::fabs(s.v - 0.6 * (1.0 - std::exp(-t / t1))));
        });
        elapsed += kTick;
    }
    CAPTURE(t2);
    CHECK(worstTwoLags < 0.01);    // within 1.7 % of the step
    CHECK(worstDriveOnly < 0.05);  // the drive's lag dominates: the servo adds ~7 ms
    CHECK(worstDriveOnly > worstTwoLags);
    CHECK(rig.plant->state().v == doctest::Approx(0.6).epsilon(0.01));
}

TEST_CASE("hard braking from 1 m/s slides further on a slippery floor, never beating the friction bound") {
    auto stoppingDistance = [](double friction, double& slip) {
        MujocoRobotParams params;
        params.friction = friction;
        Rig rig(params, {}, PlantState{0.0, 0.0, 1.0, 0.0});
        rig.command(0.0, 0.0);
        rig.run(3.0);
        CHECK(std::fabs(rig.plant->state().v) < 0.01);
        CHECK(rig.plant->physicsWarnings() == 0);
        slip = rig.plant->wheelSlipMaxMps();
        return rig.plant->state().x;
    };
    double slipLow = 0.0;
    double slipHigh = 0.0;
    const double low = stoppingDistance(0.1, slipLow);
    const double high = stoppingDistance(0.9, slipHigh);
    CAPTURE(low);
    CAPTURE(high);
    // Friction can decelerate the robot by at most mu g (the casters carry part of the weight and
    // are frictionless, so less): the sliding distance is at least v^2 / (2 mu g).
    CHECK(low >= 1.0 / (2.0 * 0.1 * kGravity));
    CHECK(high >= 1.0 / (2.0 * 0.9 * kGravity));
    CHECK(low > 3.0 * high);
    CHECK(slipLow > 0.5);  // the wheels stop almost at once and the robot slides on them
}

TEST_CASE("driving into an obstacle: one contact, at the configuration-space distance") {
    // Obstacle radius 0.5 m for a point robot = 0.35 m of cylinder + the 0.15 m footprint.
    Rig rig(MujocoRobotParams{}, {}, PlantState{}, {{2.0, 0.0, 0.5}});
    rig.command(0.5, 0.0);
    rig.run(6.0);
    const hal::host::ContactStats& c = rig.plant->contacts();
    CHECK(c.obstacleContacts == 1);
    CHECK(c.wallContacts == 0);
    CHECK(c.maxDepthM > 0.0);
    CHECK(c.maxDepthM < 0.01);
    CHECK(c.contactTimeS > 1.0);
    CHECK(rig.plant->state().x == doctest::Approx(1.5).epsilon(0.01));  // pushing against it
    CHECK(rig.plant->physicsWarnings() == 0);
}

TEST_CASE("passing an obstacle or a wall clear counts no contact, and the floor never counts") {
    const std::vector<MujocoObstacle> obstacles = {{2.0, 0.52, 0.5}, {4.0, -0.52, 0.5}};
    const std::vector<MujocoWall> walls = {{0.0, 0.25, 6.0, 0.25, 0.05}};  // contact distance 0.2 m
    Rig rig(MujocoRobotParams{}, {}, PlantState{0.0, 0.0, 0.5, 0.0}, obstacles, walls);
    rig.command(0.5, 0.0);
    rig.run(10.0);
    CHECK(rig.plant->state().x > 4.5);
    CHECK(std::fabs(rig.plant->state().y) < 0.02);
    CHECK(rig.plant->contacts().obstacleContacts == 0);
    CHECK(rig.plant->contacts().wallContacts == 0);
    CHECK(rig.plant->contacts().contactTimeS == 0.0);
    CHECK(rig.plant->contacts().maxDepthM == 0.0);
}

TEST_CASE("driving into a wall: one contact, at the footprint plus the half-thickness") {
    const std::vector<MujocoWall> walls = {{2.0, -1.0, 2.0, 1.0, 0.05}};
    Rig rig(MujocoRobotParams{}, {}, PlantState{}, {}, walls);
    rig.command(0.5, 0.0);
    rig.run(6.0);
    const hal::host::ContactStats& c = rig.plant->contacts();
    CHECK(c.wallContacts == 1);
    CHECK(c.obstacleContacts == 0);
    CHECK(c.maxDepthM > 0.0);
    CHECK(c.contactTimeS > 1.0);
    CHECK(rig.plant->state().x == doctest::Approx(1.8).epsilon(0.01));
}

TEST_CASE("scraping along a wall is one contact, not one per flicker") {
    // Heading 0.1 rad into a wall at y = 0.25 (contact at y = 0.05): the robot turns along it and
    // scrapes for seconds, its contact flickering at sub-millimetre separations.
    const std::vector<MujocoWall> walls = {{-1.0, 0.25, 8.0, 0.25, 0.05}};
    Rig rig(MujocoRobotParams{}, {}, PlantState{0.0, 0.0, 0.5, 0.1}, {}, walls);
    rig.command(0.5, 0.0);
    rig.run(8.0);
    CHECK(rig.plant->contacts().wallContacts == 1);
    CHECK(rig.plant->contacts().contactTimeS > 3.0);
    CHECK(rig.plant->state().y < 0.06);
    CHECK(rig.plant->physicsWarnings() == 0);
}

TEST_CASE("touching two obstacles one after the other counts two contacts") {
    // Drive into the first (stopped by it at x = 1), back to the start, turn left and drive into
    // the second.
    Rig rig(MujocoRobotParams{}, {}, PlantState{}, {{1.5, 0.0, 0.5}, {0.0, 1.5, 0.5}});
    rig.command(0.5, 0.0);
    rig.run(3.0);
    CHECK(rig.plant->contacts().obstacleContacts == 1);
    rig.command(-0.5, 0.0);
    rig.run(2.0);
    rig.command(0.0, M_PI / 4);
    rig.run(2.0);
    rig.command(0.5, 0.0);
    rig.run(4.0);
    CHECK(rig.plant->contacts().obstacleContacts == 2);
}

TEST_CASE("straight line and circle at a constant setpoint agree with the ideal unicycle") {
    struct Case {
        double v;
        double omega;
    };
    for (const Case c : {Case{0.5, 0.0}, Case{1.0, 0.0}, Case{0.5, 0.5}, Case{0.8, -0.6}, Case{0.3, 1.0}}) {
        const PlantState start{1.0, -2.0, c.v, 0.3};
        Rig rig(MujocoRobotParams{}, {}, start);
        rig.command(c.v, c.omega);
        double travelled = 0.0;
        int calls = 0;
        for (int k = 0; k < 40; ++k) {
            rig.plant->advance(kTick, [&](double, const PlantState&, double d) {
                travelled += d;
                ++calls;
            });
        }
        const PlantState ideal = hal::host::unicycleFlow(start, 0.0, c.omega, 4.0);
        CAPTURE(c.v);
        CAPTURE(c.omega);
        const PlantState& s = rig.plant->state();
        CHECK(std::hypot(s.x - ideal.x, s.y - ideal.y) < 0.03);
        CHECK(std::fabs(s.theta - ideal.theta) < 0.02);
        CHECK(std::fabs(s.v - c.v) < 0.01);
        CHECK(calls == 40 * 20);
        CHECK(travelled == doctest::Approx(rig.plant->pathLengthM()).epsilon(1e-12));
        CHECK(rig.plant->pathLengthM() == doctest::Approx(c.v * 4.0).epsilon(0.01));
        CHECK(rig.plant->physicsSteps() == 1600);  // 4 s of 2.5 ms steps, none lost or gained
    }
}

TEST_CASE("the observer sees the step nearest each sub-interval end when the timestep does not divide it") {
    MujocoRobotParams params;
    params.timestepS = 0.003;  // 5 ms sub-intervals are 1.67 steps
    Rig rig(params, {}, PlantState{0.0, 0.0, 0.5, 0.0});
    std::vector<double> xs;
    for (int k = 0; k < 10; ++k) {
        rig.plant->advance(kTick, [&](double, const PlantState& s, double) { xs.push_back(s.x); });
    }
    REQUIRE(xs.size() == 200);
    for (std::size_t i = 0; i < xs.size(); ++i) {
        // x = 0.5 t at the nearest 3 ms step: within 1.5 ms of the sub-interval end.
        const double t = 0.005 * static_cast<double>(i + 1);
        CHECK(std::fabs(xs[i] - 0.5 * t) <= 0.5 * 0.0015 + 1e-3);
    }
    CHECK(rig.plant->physicsSteps() == 333);  // round(1 s / 3 ms): the fraction is carried, not lost
}

TEST_CASE("odometry is the true state, heading wrapped, stamped with the clock") {
    Rig rig(MujocoRobotParams{}, {}, PlantState{0.5, 0.25, 0.0, 3.0});
    rig.command(0.0, 1.0);
    rig.run(1.0);
    hal::OdomSample sample;
    REQUIRE(rig.plant->read(sample) == hal::Status::Ok);
    CHECK(sample.valid);
    CHECK(sample.timestampUs == 1000000);
    CHECK(rig.plant->state().theta > M_PI);  // kept unwrapped
    CHECK(static_cast<double>(sample.state.theta) ==
          doctest::Approx(rig.plant->state().theta - 2.0 * M_PI).epsilon(1e-6));
    CHECK(static_cast<double>(sample.state.x) == doctest::Approx(0.5).epsilon(0.02));  // spins in place
    CHECK(static_cast<double>(sample.state.y) == doctest::Approx(0.25).epsilon(0.02));
}

TEST_CASE("a non-finite command is rejected, counted, and the drive is told to stop") {
    Rig rig(MujocoRobotParams{}, {}, PlantState{0.0, 0.0, 0.5, 0.0});
    hal::ActuatorCommand bad;
    bad.velocityMps = std::nanf("");
    CHECK(rig.plant->write(bad) == hal::Status::Invalid);
    bad.velocityMps = 0.5f;
    bad.omegaRadps = INFINITY;
    CHECK(rig.plant->write(bad) == hal::Status::Invalid);
    CHECK(rig.plant->faults().rejectedCommands == 2);
    rig.run(2.0);
    CHECK(std::fabs(rig.plant->state().v) < 0.01);
    CHECK(rig.plant->drive().v() == 0.0);
}

TEST_CASE("an obstacle no larger than the robot is rejected with a message") {
    hal::host::SimClock clock;
    std::string error;
    auto plant = MujocoPlant::create(MujocoRobotParams{}, {}, PlantState{}, {{1.0, 1.0, 1.0}, {3.0, 0.0, 0.16}}, {},
                                     clock, 20, error);
    CHECK(plant == nullptr);
    CHECK(error.find("obstacle 1") != std::string::npos);
    CHECK(error.find('\n') == std::string::npos);
    plant = MujocoPlant::create(MujocoRobotParams{}, {}, PlantState{}, {{3.0, 0.0, 0.17}}, {}, clock, 20, error);
    CHECK(plant != nullptr);
}

TEST_CASE("a timestep too long for the explicit wheel servo is rejected with the limit") {
    hal::host::SimClock clock;
    std::string error;
    MujocoRobotParams params;
    params.timestepS = 0.005;  // 0.005 * 20 / (0.0048 + 0.04) = 2.2: the free wheel would diverge
    CHECK(MujocoPlant::create(params, {}, PlantState{}, {}, {}, clock, 20, error) == nullptr);
    CHECK(error.find("too long for the wheel servo") != std::string::npos);
    params.motorInertiaKgm2 = 0.08;
    CHECK(MujocoPlant::create(params, {}, PlantState{}, {}, {}, clock, 20, error) != nullptr);
}

namespace {

// A small user robot with every required name (loads, is not driven); `skip` leaves out the
// element holding that name.
std::string userRobot(const std::string& skip) {
    std::string xml = "<mujoco>\n  <worldbody>\n";
    xml += "    <body name=\"robot\" pos=\"0 0 0.08\">\n      <freejoint/>\n";
    xml +=
        "      <geom name=\"body\" type=\"box\" size=\"0.15 0.15 0.05\" pos=\"0 0 0.05\" mass=\"20\" "
        "contype=\"0\" conaffinity=\"0\"/>\n";
    if (skip != "footprint") {
        xml +=
            "      <geom name=\"footprint\" type=\"cylinder\" size=\"0.15 0.1\" pos=\"0 0 0.1\" contype=\"0\" "
            "conaffinity=\"2\" mass=\"0.1\" priority=\"1\" friction=\"0.3 0.005 0.0001\" solref=\"0.02 2\"/>\n";
    }
    for (const double x : {0.12, -0.12}) {
        xml += "      <geom type=\"sphere\" size=\"0.03\" pos=\"" + std::to_string(x) +
               " 0 -0.05\" contype=\"0\" conaffinity=\"1\" condim=\"1\" priority=\"2\" mass=\"0.1\"/>\n";
    }
    for (const std::string side : {"left", "right"}) {
        const char* y = side == "left" ? "0.22" : "-0.22";
        xml += "      <body pos=\"0 " + std::string(y) + " 0\">\n";
        if (skip != side + "_wheel")
            xml += "        <joint name=\"" + side + "_wheel\" axis=\"0 1 0\" armature=\"0.04\"/>\n";
        xml +=
            "        <geom type=\"sphere\" size=\"0.08\" mass=\"1\" contype=\"0\" conaffinity=\"1\" "
            "priority=\"1\" friction=\"0.9 0.005 0.0001\"/>\n      </body>\n";
    }
    xml += "    </body>\n  </worldbody>\n  <actuator>\n";
    for (const std::string side : {"left", "right"}) {
        if (skip == side + "_motor" || skip == side + "_wheel") continue;
        xml += "    <velocity name=\"" + side + "_motor\" joint=\"" + side +
               "_wheel\" kv=\"20\" forcelimited=\"true\" forcerange=\"-12 12\"/>\n";
    }
    xml += "  </actuator>\n</mujoco>\n";
    return xml;
}

}  // namespace

namespace {

/// The built-in robot as a user file: its <body name="robot"> and <actuator> cut out of the
/// generated world.
std::string builtInRobotAsUserFile() {
    std::string error;
    const std::string world = hal::host::mjcfWorld(MujocoRobotParams{}, {}, {}, error);
    const std::size_t body = world.find("    <body name=\"robot\"");
    const std::size_t bodyEnd = world.find("  </worldbody>");
    const std::size_t actuator = world.find("  <actuator>");
    const std::size_t actuatorEnd = world.find("</mujoco>");
    REQUIRE(body != std::string::npos);
    REQUIRE(actuator != std::string::npos);
    return "<mujoco>\n  <worldbody>\n" + world.substr(body, bodyEnd - body) + "  </worldbody>\n" +
           world.substr(actuator, actuatorEnd - actuator) + "</mujoco>\n";
}

}  // namespace

TEST_CASE("a user robot MJCF replaces the built-in robot: the built-in one as a file drives identically") {
    const TempDir dir;
    MujocoRobotParams params;
    params.mjcfPath = dir.write("robot.xml", builtInRobotAsUserFile());
    const std::vector<MujocoObstacle> obstacles = {{2.0, 0.1, 0.5}};
    Rig user(params, {}, PlantState{}, obstacles);
    Rig builtIn(MujocoRobotParams{}, {}, PlantState{}, obstacles);
    CHECK(user.plant->mjcf().find("<include file=\"" + params.mjcfPath + "\"/>") != std::string::npos);
    CHECK(user.plant->mjcf().find("<body name=\"robot\"") == std::string::npos);
    for (Rig* rig : {&user, &builtIn}) {
        rig->command(0.5, 0.0);
        rig->run(6.0);
    }
    CHECK(user.plant->contacts().obstacleContacts == 1);
    CHECK(user.plant->contacts().obstacleContacts == builtIn.plant->contacts().obstacleContacts);
    CHECK(std::fabs(user.plant->state().x - builtIn.plant->state().x) < 1e-9);
    CHECK(std::fabs(user.plant->state().y - builtIn.plant->state().y) < 1e-9);
    CHECK(std::fabs(user.plant->state().theta - builtIn.plant->state().theta) < 1e-9);
    CHECK(user.plant->physicsWarnings() == 0);
}

TEST_CASE("a user robot MJCF missing a required name is rejected with a message naming the file") {
    const TempDir dir;
    for (const char* skip : {"footprint", "left_wheel", "right_motor"}) {
        MujocoRobotParams params;
        params.mjcfPath = dir.write(std::string("robot-") + skip + ".xml", userRobot(skip));
        hal::host::SimClock clock;
        std::string error;
        auto plant = MujocoPlant::create(params, {}, PlantState{}, {}, {}, clock, 20, error);
        CAPTURE(error);
        CHECK(plant == nullptr);
        CHECK(error.find(params.mjcfPath) != std::string::npos);
        CHECK(error.find(skip) != std::string::npos);
        CHECK(error.find('\n') == std::string::npos);
    }
    MujocoRobotParams params;
    params.mjcfPath = (dir.path / "absent.xml").string();
    hal::host::SimClock clock;
    std::string error;
    CHECK(MujocoPlant::create(params, {}, PlantState{}, {}, {}, clock, 20, error) == nullptr);
    CHECK(error.find("absent.xml") != std::string::npos);
    params.mjcfPath = dir.write("broken.xml", "<mujoco><worldbody><body name=\"robot\">");
    CHECK(MujocoPlant::create(params, {}, PlantState{}, {}, {}, clock, 20, error) == nullptr);
    CHECK(error.find("broken.xml") != std::string::npos);
    CHECK(error.find('\n') == std::string::npos);
}

TEST_CASE("the generated world has the obstacle and wall geoms the convention asks for") {
    std::string error;
    const std::string xml = hal::host::mjcfWorld(MujocoRobotParams{}, {{1.0, 2.0, 0.5}}, {{0, 0, 2, 0, 0.07}}, error);
    CHECK(error.empty());
    CHECK(xml.find("name=\"earshot_obstacle_0\" type=\"cylinder\" size=\"0.35 0.5\" pos=\"1 2 0.5\"") !=
          std::string::npos);
    CHECK(xml.find("name=\"earshot_wall_0\" type=\"box\" size=\"1 0.07 0.5\" pos=\"1 0 0.5\"") != std::string::npos);
    CHECK(xml.find("name=\"footprint\" type=\"cylinder\" size=\"0.15 ") != std::string::npos);
}
