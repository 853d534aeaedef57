# SPDX-License-Identifier: MIT
# sim_host, software in the loop: the firmware control loop on the simulated plant, the paper
# scenarios, scenario errors, determinism, shard/merge, the in-loop audio path, the command line,
# and the reliability gates that run the simulator at scale (earshot-sweep, valgrind).
if(NOT TARGET earshot_sim)
  return()
endif()
earshot_add_doctest(NAME sil SOURCES test_scenarios.cpp test_scenario_errors.cpp test_determinism.cpp
                    test_audio_in_loop.cpp test_audio_fault_in_loop.cpp test_beyond_paper.cpp
                    test_external_in_loop.cpp
                    LIBS earshot_sim earshot_test_fakes)
target_compile_definitions(sil PRIVATE EARSHOT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")

# The CLI itself: one-line errors on stderr, exit code 2, nothing on stdout.
set(_sim $<TARGET_FILE:earshot-sim>)
set(_s1 ${PROJECT_SOURCE_DIR}/sim_host/scenarios/paper-s1.toml)
function(earshot_sil_cli_error name regex)
  add_test(NAME sil_cli:${name}
           COMMAND ${CMAKE_COMMAND} -DREGEX=${regex} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake -- ${ARGN})
endfunction()
earshot_sil_cli_error(bad_flag "^earshot-sim run: .*--bogus" ${_sim} run ${_s1} --bogus)
earshot_sil_cli_error(bad_controller "^earshot-sim run: --controller: unknown controller 'fancy'" ${_sim} run ${_s1} --controller fancy)
earshot_sil_cli_error(missing_scenario "^/nonexistent.toml: cannot open scenario file" ${_sim} run /nonexistent.toml)
earshot_sil_cli_error(bad_scenario "bad-key.toml:[0-9]+: unknown key 'route.speed'" ${_sim} run ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-key.toml)
earshot_sil_cli_error(bad_type "bad-type.toml:[0-9]+: 'controller.c1' must be a number, not a string" ${_sim} run ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-type.toml)
earshot_sil_cli_error(missing_audio "missing-audio.toml:[0-9]+: audio file '.*nope.wav' cannot be opened" ${_sim} run ${CMAKE_CURRENT_SOURCE_DIR}/data/missing-audio.toml)
earshot_sil_cli_error(merge_missing "^earshot-sim merge: /nonexistent.json: cannot open" ${_sim} merge /nonexistent.json)
add_test(NAME sil_cli:run_s1_smoke COMMAND ${_sim} run ${_s1} --trials 3)
set_tests_properties(sil_cli:run_s1_smoke PROPERTIES PASS_REGULAR_EXPRESSION "Elliptical CBF \\(static\\)")

# The plot script on a traced run (Debian's python3-matplotlib, from tools/deps).
add_test(NAME sil_plots_smoke
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:earshot-sim>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/sim_host/scenarios/paper-s2.toml
                 -DPLOT=${PROJECT_SOURCE_DIR}/tools/plots/plot_run.py
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_smoke.cmake)

# The detect command line, and the audio evaluation on a small corpus.
if(EARSHOT_DEBIAN_PYTHON)
  add_test(NAME audio_detect_cli
           COMMAND ${EARSHOT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_cli.py
                   --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/cli)
  # Regression test of a measured property: the robust detector meets its targets on a small
  # seeded corpus (generated here, never committed), except those it misses on the full sets
  # (docs/audio-results.md): false ON on reverberant slams, the aero engine and the truck.
  add_test(NAME audio_eval_small
           COMMAND ${EARSHOT_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tools/audio/evaluate.py
                   --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/eval --sets small --check --regenerate
                   --known-miss neg:reverberant_slams --known-miss neg:realneg_propeller
                   --known-miss neg:realneg_truck)
  set_tests_properties(audio_eval_small PROPERTIES TIMEOUT 120 LABELS audio)
  # The critical-offset model of the paper controllers' success rates against 1000 simulated
  # trials (docs/results.md, "Why the ellipse gap does not reproduce as printed").
  add_test(NAME sil_critical_offset
           COMMAND ${EARSHOT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_critical_offset.py
                   --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/critical_offset)
  set_tests_properties(sil_critical_offset PROPERTIES TIMEOUT 300 PROCESSORS 2)
endif()

# earshot-sweep (tools/sweep: random obstacle fields through the simulator) and valgrind.
add_subdirectory(${PROJECT_SOURCE_DIR}/tools/sweep ${CMAKE_BINARY_DIR}/tools/sweep)

# The multichannel site renderer against geometric oracles, and the bearing Monte Carlo
# (earshot-sim bearing) on a few rendered sites; its command line end to end.
earshot_add_doctest(NAME sil_bearing SOURCES test_multichannel_render.cpp test_bearing_study.cpp LIBS earshot_sim)
earshot_sil_cli_error(bearing_bad_mics "^earshot-sim bearing: --mics must be 2, 3 or 4$" ${_sim} bearing --mics 5)
earshot_sil_cli_error(bearing_bad_snr "^earshot-sim bearing: --snr-min must not exceed --snr-max$" ${_sim} bearing
                      --snr-min 8 --snr-max 2)
earshot_sil_cli_error(bearing_bad_flag "^earshot-sim bearing: .*--bogus" ${_sim} bearing --bogus)
if(EARSHOT_DEBIAN_PYTHON)
  add_test(NAME sil_bearing_cli
           COMMAND ${EARSHOT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_bearing_cli.py
                   --sim $<TARGET_FILE:earshot-sim> --workdir ${CMAKE_CURRENT_BINARY_DIR}/bearing_cli)
endif()

# The grid oracle against hand-worked geometry, and the sites sweep (earshot-sweep sites).
earshot_add_doctest(NAME grid_oracle SOURCES test_grid_oracle.cpp LIBS earshot_sim)
earshot_add_doctest(NAME sweep_sites SOURCES test_sites_sweep.cpp LIBS earshot_sweep)
# The MuJoCo robot with imperfect sensing and drive in the loop, and what the robust margin buys.
if(TARGET earshot_hal_host_mujoco)
  earshot_add_doctest(NAME sil_plant SOURCES test_plant_in_loop.cpp LIBS earshot_sweep)
  target_compile_definitions(sil_plant PRIVATE EARSHOT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")
endif()
# The firmware route planner against the grid oracle, and routes in the loop (unreachable, skip).
earshot_add_doctest(NAME route_oracle SOURCES test_route_planner_oracle.cpp LIBS earshot_sim)
earshot_add_doctest(NAME sil_route SOURCES test_route_in_loop.cpp LIBS earshot_sim)

# Safety at scale: 1,000 random fields, gated on zero time inside a physical radius:
#  - static obstacles (z = 0): every barrier controller;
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
           COMMAND ${CMAKE_COMMAND} -DREGEX=${regex} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake --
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
