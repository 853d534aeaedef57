// SPDX-License-Identifier: MIT
#pragma once
// Recovery from inside a barrier (FilterParams::relax, docs/safety.md): a robot that starts or
// ends up inside a barrier (h1 < 0) steers toward the outward normal of the most violated one,
// turning in place first, then drives out. The barrier rows still filter the command.
#include "earshot/math/types.hpp"
#include "earshot/safety/filter_outputs.hpp"
#include "earshot/safety/filter_params.hpp"

namespace earshot::safety {

/// The recovery command for this tick's barrier reports, written to `command`; false (and
/// `command` untouched) when the robot is inside no barrier. A robot outside every barrier but
/// outside an obstacle's backstepped safe set (h2 < 0) while closing in on it brakes straight.
[[nodiscard]] bool recoveryCommand(const FilterParams& params, const FilterOutputs& reports, const UnicycleState& state,
                                   float dtS, Vec2f& command);

}  // namespace earshot::safety
