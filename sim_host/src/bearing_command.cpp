// SPDX-License-Identifier: MIT
// earshot-sim bearing: Monte Carlo of the bearing estimator on rendered construction sites; the
// error table on stdout, optionally every trial as JSON.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "hal_host/atomic_file.hpp"
#include "sim/bearing_study.hpp"
#include "sim/command_line.hpp"
#include "sim/commands.hpp"
#include "sim/parallel.hpp"
#include "sim/recording.hpp"

namespace sim {

int bearingCommand(int argc, char** argv) {
    CLI::App app{"Monte Carlo of the bearing estimator on rendered sites: error against the true bearing",
                 "earshot-sim bearing"};
    BearingStudyOptions o;
    std::string jsonPath;
    std::string sourcePath;
    app.add_option("--trials", o.trials, "trials (default 1000)");
    app.add_option("--mics", o.mics, "2 (a pair across the robot), 3 (triangle) or 4 (square; default)");
    app.add_option("--spacing-m", o.spacingM, "side of the square or triangle, length of the pair [m] (default 0.1)");
    app.add_option("--rate", o.sampleRateHz, "sample rate [Hz] (default 16000)");
    app.add_option("--snr-min", o.snrMinDb, "SNR per trial uniform from this [dB] (default 0)");
    app.add_option("--snr-max", o.snrMaxDb, "... to this [dB] (default 10)");
    app.add_option("--seconds", o.seconds, "audio per trial [s]; the estimate at its end is scored (default 2)");
    app.add_option("--seed", o.seed, "study seed; trial t uses a seed derived from (seed, t) (default 1)");
    app.add_option("--distance-min", o.distanceMinM, "source distance uniform from this [m] (default 3)");
    app.add_option("--distance-max", o.distanceMaxM, "... to this [m] (default 30)");
    app.add_option("--max-speed", o.maxSpeedMps, "robot speed uniform in [0, this] [m/s] (default 0: at rest)");
    app.add_option("--max-yaw-rate", o.maxYawRateRadps, "robot turn rate uniform in [-this, this] [rad/s] (default 0)");
    app.add_option("--generator-share", o.generatorShare,
                   "a generator at a random place takes this share of the noise power (default 0: none)");
    app.add_option("--source", sourcePath, "a mono recording at --rate replacing the synthetic jackhammer (looped)");
    app.add_option("--jobs", o.jobs, "worker threads (default: all cores); results do not depend on it");
    app.add_option("--json", jsonPath, "write the settings, the summary and every trial here");
    if (const auto exit = parseCommandLine(app, argc, argv)) {
        return *exit;
    }
    const std::string name = app.get_name();
    if (const std::string bad = checkBearingOptions(o); !bad.empty()) {
        return commandFailure(name, bad);
    }
    if (!sourcePath.empty()) {
        std::vector<std::int16_t> pcm;
        int rateHz = 0;
        std::string error;
        if (!readAudioFile(sourcePath, 0.0, 1e7, pcm, rateHz, error)) {
            return commandFailure(name, error);
        }
        if (rateHz != o.sampleRateHz) {
            return commandFailure(name, sourcePath + ": " + std::to_string(rateHz) + " Hz, --rate is " +
                                            std::to_string(o.sampleRateHz) + " Hz (resample it or change --rate)");
        }
        if (pcm.size() < static_cast<std::size_t>(o.sampleRateHz) / 10) {
            return commandFailure(name, sourcePath + ": shorter than 0.1 s");
        }
        o.sourceSignal.assign(pcm.begin(), pcm.end());
        o.sourceName = sourcePath;
    }
    if (!jsonPath.empty()) {
        // Fail before the run, not after it, if the file cannot be written.
        hal::host::AtomicFile probe(jsonPath);
        if (!probe.ok()) {
            return commandFailure(name, probe.error());
        }
        probe.discard();
    }

    BearingStudyResult result;
    std::string error;
    if (!runBearingStudy(o, result, error)) {
        return commandFailure(name, error);
    }
    if (!jsonPath.empty() && !hal::host::writeFileAtomic(jsonPath, bearingJson(result), error)) {
        return commandFailure(name, error);
    }
    std::fputs(bearingReport(result).c_str(), stdout);
    std::fprintf(stderr, "%s: %d trials in %.2f s on %d threads\n", name.c_str(), o.trials, result.seconds,
                 workerCount(o.jobs, static_cast<std::size_t>(o.trials)));
    return 0;
}

}  // namespace sim
