// SPDX-License-Identifier: MIT
// earshot-sim: the software-in-the-loop simulator. Dispatches to a subcommand.
#include <cstdio>
#include <cstring>

#include "sim/commands.hpp"

namespace {

struct Subcommand {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
};

constexpr Subcommand kSubcommands[] = {
    {"detect", sim::detectCommand, "run a jackhammer detector over an audio file or a live ALSA device, write a CSV"},
    {"run", sim::runCommand, "run a scenario (Monte Carlo over controllers), print the table"},
    {"merge", sim::mergeCommand, "merge the JSON summaries of --shard runs"},
    {"bearing", sim::bearingCommand, "Monte Carlo of the bearing estimator on rendered multichannel sites"},
};

void usage(std::FILE* out) {
    std::fprintf(out, "usage: earshot-sim <command> [options]   (earshot-sim <command> --help)\n");
    for (const auto& s : kSubcommands) {
        std::fprintf(out, "  %-8s %s\n", s.name, s.summary);
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
        usage(stdout);
        return 0;
    }
    for (const auto& s : kSubcommands) {
        if (std::strcmp(argv[1], s.name) == 0) {
            return s.run(argc - 1, argv + 1);
        }
    }
    std::fprintf(stderr, "earshot-sim: unknown command '%s' (try --help)\n", argv[1]);
    return 2;
}
