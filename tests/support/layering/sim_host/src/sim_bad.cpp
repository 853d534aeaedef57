// SPDX-License-Identifier: MIT
// Layering fixture: the simulator includes the board (1 violation); everything else is allowed.
#include <string>

#include "board/uart.hpp"
#include "earshot/app/loop.hpp"
#include "field.hpp"
#include "hal_host/sim_clock.hpp"
#include "sim/scenario.hpp"
