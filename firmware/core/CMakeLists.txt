# SPDX-License-Identifier: MIT
# The pure safety core: no HAL, no I/O, no clock, no heap, no exceptions, single precision.
# src/<area>/ mirrors include/earshot/<area>/; src/qp/ also holds the solver's private kernels.
file(GLOB_RECURSE EARSHOT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(earshot_core STATIC ${EARSHOT_CORE_SOURCES})
target_include_directories(earshot_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The helper flag targets are build-only ($<BUILD_INTERFACE>): the installed package does not
# impose the project's warnings or language subset on its consumers (docs/install.md).
target_link_libraries(earshot_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:earshot_warnings>
                      $<BUILD_INTERFACE:earshot_embedded>)
target_compile_features(earshot_core PUBLIC cxx_std_20)
# Code that uses the core computes the same floats as the core only with the project's float
# flags (tools/cmake/EarshotFlags.cmake; every project target has them already, so this adds
# nothing to the project's own command lines): they are usage requirements of the core.
if(NOT DEFINED EARSHOT_FLOAT_FLAGS)
  message(FATAL_ERROR "include tools/cmake/EarshotFlags.cmake before adding firmware/core")
endif()
target_compile_options(earshot_core INTERFACE ${EARSHOT_FLOAT_FLAGS})
# Every translation unit that sees core headers agrees on Eigen's configuration.
target_compile_definitions(earshot_core PUBLIC EIGEN_NO_MALLOC EIGEN_MPL2_ONLY EIGEN_NO_IO
                           EIGEN_STACK_ALLOCATION_LIMIT=1024)
target_compile_options(earshot_core PRIVATE -fstack-usage)
# The route planner is the core's largest loop nest: on the MCU it is built for speed (-O2)
# rather than size, which takes a fifth off a plan's instructions for a few KiB of flash.
# -O2 keeps IEEE float semantics (no -ffast-math), so host and MCU stay bit-exact.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "arm|cortex")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/nav/planning_map.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/src/nav/route_planner.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/src/nav/tangent.cpp PROPERTIES COMPILE_OPTIONS -O2)
endif()
