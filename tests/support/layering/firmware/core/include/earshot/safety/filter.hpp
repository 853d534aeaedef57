// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: the core's filter.
