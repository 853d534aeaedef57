// SPDX-License-Identifier: MIT
// mujoco_plant_bench [--repeats N] [--seconds S] [--timestep DT]
// The MuJoCo plant's cost: the built-in robot drives a figure-eight (0.8 m/s, two circles of
// 0.64 m radius per 10 s) for S simulated seconds (default 20) at a 10 Hz control rate with 20
// observer sub-intervals per tick, as the simulator runs it, among 2 or 16 obstacles and 4 walls.
// Prints, as the median of N repeats (default 5), the wall and the thread CPU time per simulated
// second (world generation, MJCF load and compile included), the creation time and the physics
// steps per wall second. On a shared machine the CPU time is the cost; the wall time adds waiting.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "hal_host/clocks.hpp"
#include "hal_host/mujoco_plant.hpp"

namespace {

using hal::host::MujocoObstacle;
using hal::host::MujocoWall;

struct Run {
    double createS = 0.0;
    double totalS = 0.0;
    double cpuS = 0.0;  ///< this thread's CPU time: what the run costs on a shared, loaded machine
    std::uint64_t steps = 0;
    int warnings = 0;
    std::uint32_t contacts = 0;
};

double threadCpuS() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<MujocoObstacle> obstacleRing(int count) {
    // Outside the figure-eight (|x| <= 0.7, |y| <= 1.3 m): the robot never touches them, as in
    // most of a scenario's ticks.
    std::vector<MujocoObstacle> out;
    for (int i = 0; i < count; ++i) {
        const double angle = 2.0 * M_PI * i / count;
        const double ring = 3.0 + 1.5 * (i % 2);
        out.push_back({ring * std::cos(angle), ring * std::sin(angle), 0.5});
    }
    return out;
}

Run runOnce(int obstacleCount, double seconds, double timestepS) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const double cpu0 = threadCpuS();
    hal::host::MujocoRobotParams params;
    params.timestepS = timestepS;
    const std::vector<MujocoWall> walls = {{-6, -6, 6, -6}, {6, -6, 6, 6}, {6, 6, -6, 6}, {-6, 6, -6, -6}};
    hal::host::SimClock clock;
    std::string error;
    auto plant = hal::host::MujocoPlant::create(params, {}, {}, obstacleRing(obstacleCount), walls, clock, 20, error);
    if (!plant) {
        std::fprintf(stderr, "mujoco_plant_bench: %s\n", error.c_str());
        std::exit(1);
    }
    const auto t1 = Clock::now();
    const double tick = 0.1;
    const int ticks = static_cast<int>(std::lround(seconds / tick));
    const double turnRate = 2.0 * M_PI / 5.0;
    double sink = 0.0;
    for (int k = 0; k < ticks; ++k) {
        const double t = k * tick;
        hal::OdomSample odom;
        (void)plant->read(odom);
        hal::ActuatorCommand command;
        command.velocityMps = 0.8f;
        command.omegaRadps = static_cast<float>(std::fmod(t, 10.0) < 5.0 ? turnRate : -turnRate);
        (void)plant->write(command);
        plant->advance(tick,
                       [&](double, const hal::host::PlantState& s, double travelled) { sink += s.x + travelled; });
        clock.advance(100000);
    }
    const auto t2 = Clock::now();
    Run run;
    run.cpuS = threadCpuS() - cpu0;
    run.createS = std::chrono::duration<double>(t1 - t0).count();
    run.totalS = std::chrono::duration<double>(t2 - t0).count() + (sink == 12345.678 ? 1e-9 : 0.0);
    run.steps = plant->physicsSteps();
    run.warnings = plant->physicsWarnings();
    run.contacts = plant->contacts().obstacleContacts + plant->contacts().wallContacts;
    return run;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int repeats = 5;
    double seconds = 20.0;
    double timestepS = hal::host::MujocoRobotParams{}.timestepS;
    for (int i = 1; i < argc; ++i) {
        const bool hasValue = i + 1 < argc;
        if (std::strcmp(argv[i], "--repeats") == 0 && hasValue) {
            repeats = std::atoi(argv[++i]);
        } else if (std::strcmp(argv[i], "--seconds") == 0 && hasValue) {
            seconds = std::atof(argv[++i]);
        } else if (std::strcmp(argv[i], "--timestep") == 0 && hasValue) {
            timestepS = std::atof(argv[++i]);
        } else {
            std::fprintf(stderr, "mujoco_plant_bench: unknown argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (repeats < 1 || !(seconds > 0.0) || !(timestepS > 0.0)) {
        std::fprintf(stderr, "mujoco_plant_bench: --repeats >= 1, --seconds > 0, --timestep > 0\n");
        return 2;
    }
    std::printf("figure-eight, %.1f simulated s, timestep %.4g s, median of %d\n", seconds, timestepS, repeats);
    std::printf("%-24s %14s %13s %10s %14s %9s\n", "world", "ms wall/sim s", "ms CPU/sim s", "create ms",
                "steps/wall s", "warnings");
    for (const int obstacles : {2, 16}) {
        std::vector<double> perSimSecond;
        std::vector<double> cpuPerSimSecond;
        std::vector<double> create;
        std::vector<double> stepsPerSecond;
        int warnings = 0;
        for (int r = 0; r < repeats; ++r) {
            const Run run = runOnce(obstacles, seconds, timestepS);
            perSimSecond.push_back(1e3 * run.totalS / seconds);
            cpuPerSimSecond.push_back(1e3 * run.cpuS / seconds);
            create.push_back(1e3 * run.createS);
            stepsPerSecond.push_back(static_cast<double>(run.steps) / (run.totalS - run.createS));
            warnings += run.warnings;
        }
        const std::string world = std::to_string(obstacles) + " obstacles, 4 walls";
        std::printf("%-24s %14.3f %13.3f %10.3f %14.0f %9d\n", world.c_str(), median(perSimSecond),
                    median(cpuPerSimSecond), median(create), median(stepsPerSecond), warnings);
    }
    return 0;
}
