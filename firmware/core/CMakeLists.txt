# SPDX-License-Identifier: MIT
# The pure safety core: no HAL, no I/O, no clock, no heap, no exceptions, single precision.
# src/<area>/ mirrors include/earshot/<area>/; src/qp/ also holds the solver's private kernels.
file(GLOB_RECURSE EARSHOT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(earshot_core STATIC ${EARSHOT_CORE_SOURCES})
target_include_directories(earshot_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(earshot_core PUBLIC Eigen3::Eigen PRIVATE earshot_warnings earshot_embedded)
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
