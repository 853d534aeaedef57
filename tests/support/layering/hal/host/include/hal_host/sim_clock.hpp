// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a host port implementation.
