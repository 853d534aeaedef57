# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(earshot VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(EARSHOT_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

include(tools/cmake/EarshotFlags.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
enable_testing()  # before any subdirectory, so tests anywhere (hal/mps2 included) are registered

add_subdirectory(firmware)
add_subdirectory(hal)
# cmake --install: headers, libraries, the earshot CMake package and earshot.pc (docs/install.md).
include(tools/cmake/EarshotInstall.cmake)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(doctest 2.4 REQUIRED)
  include(doctest)
  add_subdirectory(sim_host)
  add_subdirectory(tests)
  add_subdirectory(tools/bench)
  # The Python module `earshot` (python/): only where Debian's pybind11 and python3-dev are found.
  add_subdirectory(python)
else()
  # Cross build (mcu-* presets): hal/mps2 (added by hal/) builds the firmware ELFs and their
  # ctest gates; tests/pil builds the host side of the processor-in-the-loop test.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/pil/CMakeLists.txt)
    add_subdirectory(tests/pil)
  endif()
endif()

# firmware/core must stay pure: it may not link anything from hal/ or sim_host/.
include(tools/cmake/EarshotPurity.cmake)
earshot_assert_pure(earshot_core)
