// SPDX-License-Identifier: MIT
#include "sim/command_line.hpp"

#include <cstdio>

namespace sim {

std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {
            return app.exit(e);  // --help
        }
        return commandFailure(app.get_name(), e.what());
    }
    return std::nullopt;
}

int commandFailure(const std::string& name, const std::string& message) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), message.c_str());
    return 2;
}

}  // namespace sim
