# SPDX-License-Identifier: MIT
# Reliability (docs/reliability.md): control-loop fault handling with fake ports, safety at scale
# over random obstacle fields (earshot-sweep), and valgrind memcheck on a short simulator run.
if(NOT TARGET earshot_sim)
  return()
endif()

add_subdirectory(${PROJECT_SOURCE_DIR}/tools/sweep ${CMAKE_BINARY_DIR}/tools/sweep)

# Safety at scale (issue 7): 1,000 random fields, gated on zero time inside a physical radius:
#  - static obstacles (z = 0, as the issue defines the sweep): every barrier controller;
#  - a switching audio risk: the beyond-paper controllers (the paper's instant inflation does
#    enter physical radii under switching, by design of the paper: docs/reliability.md reports it).
# Release only (a few seconds there); the other builds run a 40-field smoke with the same gates.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT EARSHOT_SANITIZE)
  set(_fields 1000)
  set(_suffix "")
else()
  set(_fields 40)
  set(_suffix "_smoke")
endif()
add_test(NAME sweep_random_fields_static${_suffix}
         COMMAND earshot-sweep --trials ${_fields} --seed 1 --jobs 2 --risk off --controllers barrier)
add_test(NAME sweep_random_fields_switching${_suffix}
         COMMAND earshot-sweep --trials ${_fields} --seed 1 --jobs 2 --risk switching
                 --controllers circular-plus,elliptical-plus)
get_property(_sweep_tests DIRECTORY PROPERTY TESTS)
list(FILTER _sweep_tests INCLUDE REGEX "^sweep_random")
set_tests_properties(${_sweep_tests} PROPERTIES LABELS "reliability" TIMEOUT 300 PROCESSORS 2)

# Bad flags of earshot-sweep: one line on stderr naming the flag, non-zero exit, nothing on stdout.
foreach(bad "trials;0;--trials" "controllers;bogus;--controllers" "jobs;-3;--jobs")
  list(GET bad 0 flag)
  list(GET bad 1 value)
  list(GET bad 2 regex)
  add_test(NAME sweep_bad_${flag}
           COMMAND ${CMAKE_COMMAND} -DREGEX=${regex} -P ${PROJECT_SOURCE_DIR}/tests/sil/expect_error.cmake --
                   $<TARGET_FILE:earshot-sweep> --${flag} ${value})
  set_tests_properties(sweep_bad_${flag} PROPERTIES LABELS "reliability")
endforeach()

# valgrind memcheck on a short closed-loop run (host-debug only: valgrind cannot run ASan builds,
# and -O0 keeps its reports readable).
find_program(EARSHOT_VALGRIND valgrind)
if(EARSHOT_VALGRIND AND CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT EARSHOT_SANITIZE AND NOT EARSHOT_FUZZ)
  add_test(NAME valgrind_sim_run
           COMMAND ${EARSHOT_VALGRIND} --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect
                   --quiet $<TARGET_FILE:earshot-sim> run ${PROJECT_SOURCE_DIR}/sim_host/scenarios/paper-s1.toml
                   --trials 2 --jobs 1)
  set_tests_properties(valgrind_sim_run PROPERTIES LABELS "reliability;valgrind" TIMEOUT 300)
endif()

file(GLOB EARSHOT_RELIABILITY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(EARSHOT_RELIABILITY_TESTS AND TARGET earshot_app)
  earshot_add_doctest(NAME reliability SOURCES ${EARSHOT_RELIABILITY_TESTS} LIBS earshot_app earshot_core)
endif()
