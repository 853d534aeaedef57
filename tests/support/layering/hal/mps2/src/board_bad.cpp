// SPDX-License-Identifier: MIT
// Layering fixture: the board includes a host port, the simulator and a tool's header found
// through an include path (3 violations); the board, the app and the ports are allowed.
#include "board/uart.hpp"
#include "earshot/app/loop.hpp"
#include "field.hpp"
#include "hal/clock.hpp"
#include "hal_host/sim_clock.hpp"
#include "sim/scenario.hpp"
