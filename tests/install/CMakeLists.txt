# SPDX-License-Identifier: MIT
# The installed package from outside the tree (examples/consumer, docs/install.md):
#   install_consumer.host    installs this build, then configures, builds and runs the consumer
#                            against it, through CMake and through pkg-config;
#   install_consumer.mcu-m4  cross-builds the libraries for Cortex-M4 (as the mcu-m4 preset
#                            does), installs them, links the consumer as a firmware, checks it
#                            for heap symbols (tools/fw/symbol_gate.py) and runs it under QEMU.
# Everything they write stays under ${CMAKE_BINARY_DIR}/install-test.
#
# On by default in the Release build only (the host-release preset): the package does not
# depend on the host build type, and the MCU half compiles the core and the app a second time
# (about 15 s of two idle cores; both tests together take about 20 s after a fresh build),
# which the other host presets need not repeat.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT EARSHOT_SANITIZE AND NOT EARSHOT_FUZZ)
  set(_earshot_install_test_default ON)
else()
  set(_earshot_install_test_default OFF)
endif()
option(EARSHOT_INSTALL_TEST "Test the installed package with examples/consumer (host and Cortex-M4)"
       ${_earshot_install_test_default})
if(NOT EARSHOT_INSTALL_TEST)
  return()
endif()

find_program(EARSHOT_PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
if(NOT EARSHOT_DEBIAN_PYTHON)
  message(FATAL_ERROR "EARSHOT_INSTALL_TEST needs /usr/bin/python3 (tools/fw/symbol_gate.py)")
endif()
set(_earshot_install_test_args
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/install-test
    -DGENERATOR=${CMAKE_GENERATOR} -DCTEST=${CMAKE_CTEST_COMMAND} -DPYTHON=${EARSHOT_DEBIAN_PYTHON})
add_test(NAME install_consumer.host
         COMMAND ${CMAKE_COMMAND} ${_earshot_install_test_args} -DMODE=host -DHOST_C=${CMAKE_C_COMPILER}
                 -DHOST_CXX=${CMAKE_CXX_COMPILER} -DPKG_CONFIG=${EARSHOT_PKG_CONFIG} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
add_test(NAME install_consumer.mcu-m4
         COMMAND ${CMAKE_COMMAND} ${_earshot_install_test_args} -DMODE=mcu -DMCU=cortex-m4 -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install_consumer.host PROPERTIES LABELS install TIMEOUT 120)
set_tests_properties(install_consumer.mcu-m4 PROPERTIES LABELS install TIMEOUT 300)
