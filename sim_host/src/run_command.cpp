// SPDX-License-Identifier: MIT
// Placeholder until the run subcommand lands: fails loudly, never pretends to work.
#include <cstdio>

#include "sim/commands.hpp"

namespace sim {
int runCommand(int /*argc*/, char** /*argv*/) {
    std::fprintf(stderr, "earshot-sim run: not implemented yet\n");
    return 2;
}
}  // namespace sim
