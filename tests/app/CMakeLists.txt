# SPDX-License-Identifier: MIT
# firmware/app: the control loop over the fakes of its ports (tests/fakes), its fault handling
# (docs/reliability.md), goal handling, statistics and the in-loop audio risk stage.
earshot_add_doctest(NAME app SOURCES test_control_loop.cpp test_loop_faults.cpp
                    LIBS earshot_app earshot_core earshot_test_fakes)
