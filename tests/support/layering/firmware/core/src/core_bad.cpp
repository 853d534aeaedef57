// SPDX-License-Identifier: MIT
// Layering fixture: core includes app, a port, a host port, the simulator, the board and a heap
// facility (6 violations); Eigen, the core and <cstdint> are allowed.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "board/uart.hpp"
#include "earshot/app/loop.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/filter.hpp"
#include "hal/clock.hpp"
#include "hal_host/sim_clock.hpp"
#include "sim/scenario.hpp"
// #include "sim/scenario.hpp"  (a comment is not an include)
