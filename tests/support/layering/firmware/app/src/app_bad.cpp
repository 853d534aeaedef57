// SPDX-License-Identifier: MIT
// Layering fixture: app includes a host port, the board, the simulator and a test fake
// (4 violations); the core, the app and the ports are allowed.
#include <cstdint>

#include "board/uart.hpp"
#include "earshot/app/loop.hpp"
#include "earshot/safety/filter.hpp"
#include "fakes/fake_clock.hpp"
#include "hal/clock.hpp"
#include "hal_host/sim_clock.hpp"
#include "sim/scenario.hpp"
