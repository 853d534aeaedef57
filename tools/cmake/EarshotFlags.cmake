# SPDX-License-Identifier: MIT
# Flags shared by every target. Host and MCU must compute the same floats, so FP contraction
# (FMA fusion) is off everywhere and math functions never touch errno (lets sqrt inline).
# earshot_core also carries them as INTERFACE options (firmware/core/CMakeLists.txt), so code
# built against the installed package gets them too (docs/install.md).
set(EARSHOT_FLOAT_FLAGS -ffp-contract=off -fno-math-errno)
add_compile_options(${EARSHOT_FLOAT_FLAGS})

option(EARSHOT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang++ only)" OFF)
if(EARSHOT_FUZZ)
  # Coverage instrumentation for everything the fuzzers reach; the fuzzer main links only into them.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(EARSHOT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Strict warnings as errors, for every project target (link it PRIVATE).
add_library(earshot_warnings INTERFACE)
target_compile_options(earshot_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Wcast-qual -Wformat=2
  -Wimplicit-fallthrough -Werror)

# The firmware language subset: no exceptions, no RTTI, no guarded statics, no heap in Eigen.
add_library(earshot_embedded INTERFACE)
target_compile_options(earshot_embedded INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>
  -Wfloat-conversion)
