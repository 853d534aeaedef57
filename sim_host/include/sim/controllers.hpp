// SPDX-License-Identifier: MIT
#pragma once
// The controllers a study can run, by name. Add a row to kControllers to add one.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "earshot/safety/filter_params.hpp"

namespace sim {

struct ControllerSpec {
    std::string_view name;   ///< command-line and JSON name
    std::string_view label;  ///< table row, as in the paper
    earshot::safety::BarrierMode mode;
    bool usesAudio;  ///< label gets "(audio)" when the scenario has audio, else "(static)"
    /// Beyond the paper (docs/safety.md): walls as barriers, governed (rate-limited, safe)
    /// inflation, the never-infeasible relaxation chain with recovery, deadlock resolution.
    bool beyondPaper = false;
};

inline constexpr std::array<ControllerSpec, 5> kControllers{{
    {"nominal", "Nominal Control", earshot::safety::BarrierMode::Nominal, false, false},
    {"circular", "Circular CBF", earshot::safety::BarrierMode::Circular, true, false},
    {"elliptical", "Elliptical CBF", earshot::safety::BarrierMode::Elliptical, true, false},
    {"circular-plus", "Circular CBF+", earshot::safety::BarrierMode::Circular, true, true},
    {"elliptical-plus", "Elliptical CBF+", earshot::safety::BarrierMode::Elliptical, true, true},
}};

/// The paper's three (what "paper" selects).
inline constexpr int kPaperControllers = 3;

/// Index into kControllers, or -1.
[[nodiscard]] int findController(std::string_view name);

/// "all", "paper" (the paper's three), "barrier" (all but nominal) or a comma-separated list of
/// names and those words -> indices (in
/// kControllers order, no duplicates).
/// False with a message naming the bad entry.
[[nodiscard]] bool parseControllers(std::string_view list, std::vector<int>& out, std::string& error);

/// The table label of a controller for a scenario with or without audio.
[[nodiscard]] std::string controllerLabel(int index, bool scenarioHasAudio);

}  // namespace sim
