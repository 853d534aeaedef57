// SPDX-License-Identifier: MIT
#pragma once
// Layering fixture: a test fake.
