// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a core math header.
