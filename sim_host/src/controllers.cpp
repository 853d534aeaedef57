// SPDX-License-Identifier: MIT
#include "sim/controllers.hpp"

namespace sim {

int findController(std::string_view name) {
    for (std::size_t i = 0; i < kControllers.size(); ++i) {
        if (kControllers[i].name == name) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

bool parseControllers(std::string_view list, std::vector<int>& out, std::string& error) {
    std::vector<bool> chosen(kControllers.size(), false);
    std::size_t pos = 0;
    while (pos <= list.size()) {
        const std::size_t comma = list.find(',', pos);
        const std::string_view item = list.substr(pos, comma == std::string_view::npos ? list.npos : comma - pos);
        if (item == "all") {
            chosen.assign(kControllers.size(), true);
        } else if (item == "paper") {
            for (int i = 0; i < kPaperControllers; ++i) chosen[static_cast<std::size_t>(i)] = true;
        } else if (item == "barrier") {
            for (std::size_t i = 0; i < kControllers.size(); ++i) {
                chosen[i] = chosen[i] || kControllers[i].mode != earshot::safety::BarrierMode::Nominal;
            }
        } else {
            const int i = findController(item);
            if (i < 0) {
                std::string names;
                for (const auto& c : kControllers) {
                    names += std::string(c.name) + "|";
                }
                error = "unknown controller '" + std::string(item) + "' (use " + names + "paper|barrier|all)";
                return false;
            }
            chosen[static_cast<std::size_t>(i)] = true;
        }
        if (comma == std::string_view::npos) {
            break;
        }
        pos = comma + 1;
    }
    out.clear();
    for (std::size_t i = 0; i < chosen.size(); ++i) {
        if (chosen[i]) {
            out.push_back(static_cast<int>(i));
        }
    }
    return true;
}

std::string controllerLabel(int index, bool scenarioHasAudio) {
    const ControllerSpec& c = kControllers[static_cast<std::size_t>(index)];
    std::string label(c.label);
    if (c.usesAudio) {
        label += scenarioHasAudio ? " (audio)" : " (static)";
    }
    return label;
}

}  // namespace sim
