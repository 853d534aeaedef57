// SPDX-License-Identifier: MIT
#pragma once
// Subcommands of earshot-sim. Each takes the arguments after its name (argv[0] is the
// subcommand name) and returns the process exit code. Errors go to stderr as one line.

namespace sim {

int detectCommand(int argc, char** argv);  ///< earshot-sim detect FILE ...
int runCommand(int argc, char** argv);     ///< earshot-sim run SCENARIO.toml ...
int mergeCommand(int argc, char** argv);   ///< earshot-sim merge SHARD.json ...

}  // namespace sim
