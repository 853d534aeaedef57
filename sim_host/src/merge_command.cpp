// SPDX-License-Identifier: MIT
// Placeholder until the merge subcommand lands: fails loudly, never pretends to work.
#include <cstdio>

#include "sim/commands.hpp"

namespace sim {
int mergeCommand(int /*argc*/, char** /*argv*/) {
    std::fprintf(stderr, "earshot-sim merge: not implemented yet\n");
    return 2;
}
}  // namespace sim
