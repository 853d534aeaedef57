# SPDX-License-Identifier: MIT
# A project outside the Earshot tree, built against an installed earshot package
# (docs/install.md). Point CMAKE_PREFIX_PATH at the install prefix.
#   host:     cmake -S . -B build -DCMAKE_PREFIX_PATH=<host prefix>
#   firmware: cmake -S . -B build -DCMAKE_PREFIX_PATH=<mcu prefix> -DEARSHOT_MCU=cortex-m4
#                   -DCMAKE_TOOLCHAIN_FILE=<earshot>/tools/cmake/arm-none-eabi.cmake
# The firmware is an ELF for QEMU mps2 with the start-up and linker script in mps2/; `ctest`
# runs it (under QEMU when cross compiling: the toolchain file's emulator) and passes on exit 0.
cmake_minimum_required(VERSION 3.25)
project(earshot_consumer LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Optimised, and with NDEBUG: on the MCU an assert would link fprintf and so the heap.
  if(CMAKE_CROSSCOMPILING)
    set(CMAKE_BUILD_TYPE MinSizeRel)
  else()
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()
set(CMAKE_CXX_EXTENSIONS OFF)

# earshot::core brings C++20, the float flags (-ffp-contract=off -fno-math-errno) and the
# Eigen configuration; earshot::app the control loop and the HAL port interfaces.
find_package(earshot 0.1 REQUIRED)

add_executable(earshot_consumer main.cpp)
target_link_libraries(earshot_consumer PRIVATE earshot::app earshot::core)
target_compile_options(earshot_consumer PRIVATE -Wall -Wextra -Werror)

if(CMAKE_CROSSCOMPILING)
  if(NOT earshot_MCU)
    message(FATAL_ERROR "the earshot package at ${earshot_DIR} is a host build: install an MCU build")
  endif()
  # QEMU's mps2 boards: AN386 (M4) and AN500 (M7) share a memory map; AN505 (M33, Secure) differs.
  if(earshot_MCU STREQUAL "cortex-m33")
    set(EARSHOT_CONSUMER_BOARD "mps2-an505")
    set(EARSHOT_CONSUMER_FLASH 0x10000000)
    set(EARSHOT_CONSUMER_RAM 0x38000000)
  else()
    set(EARSHOT_CONSUMER_BOARD "mps2-an386 and mps2-an500")
    set(EARSHOT_CONSUMER_FLASH 0x00000000)
    set(EARSHOT_CONSUMER_RAM 0x20000000)
  endif()
  configure_file(mps2/mps2.ld.in ${CMAKE_CURRENT_BINARY_DIR}/mps2.ld @ONLY)
  target_sources(earshot_consumer PRIVATE mps2/startup.c mps2/report_semihost.cpp)
  target_link_options(earshot_consumer PRIVATE -T${CMAKE_CURRENT_BINARY_DIR}/mps2.ld
                      -Wl,-Map=$<TARGET_FILE:earshot_consumer>.map)
  set_target_properties(earshot_consumer PROPERTIES SUFFIX .elf LINK_DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/mps2.ld)
else()
  target_sources(earshot_consumer PRIVATE report_host.cpp)
endif()

enable_testing()
add_test(NAME earshot_consumer COMMAND earshot_consumer)
