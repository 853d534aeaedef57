// SPDX-License-Identifier: MIT
// Placeholder until the detect subcommand lands: fails loudly, never pretends to work.
#include <cstdio>

#include "sim/commands.hpp"

namespace sim {
int detectCommand(int /*argc*/, char** /*argv*/) {
    std::fprintf(stderr, "earshot-sim detect: not implemented yet\n");
    return 2;
}
}  // namespace sim
