// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a port header includes the core's filter and the app (2 violations); other
// ports and the core's math are allowed.
#include <cstdint>

#include "earshot/app/loop.hpp"
#include "earshot/math/types.hpp"
#include "earshot/safety/filter.hpp"
#include "hal/clock.hpp"
