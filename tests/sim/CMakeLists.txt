# SPDX-License-Identifier: MIT
# Software-in-the-loop tests: the firmware control loop on the simulated plant, the paper
# scenarios, scenario errors, determinism, shard/merge and the in-loop audio path.
earshot_add_doctest(NAME sil SOURCES test_plant.cpp test_app_loop.cpp test_scenarios.cpp
                    test_scenario_errors.cpp test_determinism.cpp test_audio_in_loop.cpp
                    test_beyond_paper.cpp
                    LIBS earshot_sim)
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
