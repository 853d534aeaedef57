// SPDX-License-Identifier: MIT
#pragma once
// The command-line conventions of the host tools: --help on stdout with exit 0; any error as one
// line "NAME: what" on stderr with exit 2.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace sim {

/// Parses argv into app. Empty when the command should go on; otherwise its exit code, after
/// the help (0) or the error line (2) was printed. NAME is app.get_name().
[[nodiscard]] std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv);

/// Prints "NAME: message" on stderr and returns 2.
int commandFailure(const std::string& name, const std::string& message);

}  // namespace sim
