// SPDX-License-Identifier: MIT
// earshot-sweep: safety at scale over random obstacle fields (docs/reliability.md).
#include "sweep.hpp"

int main(int argc, char** argv) { return sweep::sweepMain(argc, argv); }
