// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a board header.
