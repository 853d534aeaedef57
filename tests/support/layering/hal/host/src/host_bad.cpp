// SPDX-License-Identifier: MIT
// Layering fixture: a host port includes the simulator and the board (2 violations); ports,
// the core and the app are allowed.
#include <vector>

#include "board/uart.hpp"
#include "earshot/app/loop.hpp"
#include "earshot/safety/filter.hpp"
#include "hal/clock.hpp"
#include "hal_host/sim_clock.hpp"
#include "sim/scenario.hpp"
