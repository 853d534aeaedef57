// SPDX-License-Identifier: MIT
// Deliberately impure: the purity check must reject this file (negative control).
#include <iostream>
int impure() { return static_cast<int>(reinterpret_cast<long>(new int(1))); }
