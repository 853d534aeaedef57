# SPDX-License-Identifier: MIT
# libFuzzer targets (clang only: the host-fuzz preset). Each runs briefly under ctest from the
# committed seed corpus copied into the build tree (new inputs land there, not in the source).
# Run one for hours: build/host-fuzz/bin/fuzz_qp -max_total_time=36000 build/host-fuzz/corpus/qp
if(NOT EARSHOT_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EARSHOT_FUZZ needs clang++ (libFuzzer)")
endif()

set(EARSHOT_FUZZ_SECONDS 12 CACHE STRING "ctest run time of each fuzzer")
# A fixed seed keeps the gate reproducible: a run explores the same inputs in the same order, so
# it only differs in how far it gets in the time. Long runs (docs/reliability.md) use fresh seeds.
set(EARSHOT_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the ctest runs")

function(earshot_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${F_LIBS} earshot_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer -Wno-double-promotion)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(seed ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(work ${CMAKE_BINARY_DIR}/corpus/${name})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1
                   $<TARGET_FILE:${name}> -max_total_time=${EARSHOT_FUZZ_SECONDS} -seed=${EARSHOT_FUZZ_SEED} -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1 ${work} ${seed})
  set_tests_properties(${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED ${name}_corpus)
  add_test(NAME ${name}_corpus COMMAND ${CMAKE_COMMAND} -E make_directory ${work})
  set_tests_properties(${name}_corpus PROPERTIES FIXTURES_SETUP ${name}_corpus)
endfunction()

earshot_add_fuzzer(fuzz_qp SOURCES fuzz_qp.cpp LIBS earshot_core)
earshot_add_fuzzer(fuzz_filter SOURCES fuzz_filter.cpp LIBS earshot_core)
foreach(extra IN ITEMS audio_file pcm_stream scenario detectors)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${extra}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${extra}.cmake)
  endif()
endforeach()

# The fuzz preset builds only this target (and what it needs).
get_property(_fuzzers DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
list(FILTER _fuzzers INCLUDE REGEX "^fuzz_")
add_custom_target(fuzzers DEPENDS ${_fuzzers})
