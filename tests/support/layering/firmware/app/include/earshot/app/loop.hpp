// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: an app header.
