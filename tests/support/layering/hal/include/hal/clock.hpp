// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a port header.
