// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a tool's header.
