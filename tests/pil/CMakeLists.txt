# SPDX-License-Identifier: MIT
# Processor-in-the-loop test (cross build only): the firmware trial under QEMU against the host
# build of the same trial (hal/mps2 builds both); tools/fw/pil_compare.py fails the test when
# any tick's position differs by more than 1e-4 m or the runs differ in length or outcome.
get_property(host_trial GLOBAL PROPERTY EARSHOT_PIL_HOST_TRIAL)
if(NOT host_trial OR NOT TARGET fw_trial)
  return()
endif()
add_test(NAME pil.paper-s2
         COMMAND ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/pil_compare.py
                 --host ${host_trial} --tolerance-m 1e-4
                 --firmware "$<TARGET_FILE:fw_trial>" -- ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(pil.paper-s2 PROPERTIES LABELS "mcu;pil" TIMEOUT 120)
# Negative control: the same comparison with 2e-4 m added to the host's x from the middle of
# the run must be reported as a failure (exit 1), so the PIL test is shown to be able to fail.
add_test(NAME pil.paper-s2.negative-control
         COMMAND ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/expect_gate_failure.py --
                 ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/pil_compare.py
                 --host ${host_trial} --tolerance-m 1e-4 --inject-host-error-m 2e-4
                 --firmware "$<TARGET_FILE:fw_trial>" -- ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(pil.paper-s2.negative-control PROPERTIES LABELS "mcu;pil" TIMEOUT 120)

# The route layer on the target: the route benchmark's plan and episode digests (walled sites,
# 16 obstacles, 8 walls, "-plus" loops) against the host build of the same code, bit for bit.
get_property(host_route GLOBAL PROPERTY EARSHOT_PIL_HOST_ROUTE)
if(host_route AND TARGET fw_bench_route)
  add_test(NAME pil.route
           COMMAND ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/route_compare.py --host ${host_route}
                   --firmware "$<TARGET_FILE:fw_bench_route>" -- ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(pil.route PROPERTIES LABELS "mcu;pil" TIMEOUT 300)
  add_test(NAME pil.route.negative-control
           COMMAND ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/expect_gate_failure.py --
                   ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/route_compare.py --host ${host_route}
                   --inject-host-difference --firmware "$<TARGET_FILE:fw_bench_route>" --
                   ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(pil.route.negative-control PROPERTIES LABELS "mcu;pil" TIMEOUT 300)
endif()

# The trial generator's input errors: one line naming the file and the problem, exit 1.
foreach(case bad_syntax:not.valid.TOML no_route:missing.table..route. no_audio:needs..audio.)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 file)
  list(GET parts 1 regex)
  add_test(NAME gen_trial.rejects.${file}
           COMMAND ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/expect_gate_failure.py --
                   ${EARSHOT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/fw/gen_trial.py
                   --scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/${file}.toml
                   --out-dir ${CMAKE_CURRENT_BINARY_DIR}/rejected-${file})
  set_tests_properties(gen_trial.rejects.${file} PROPERTIES LABELS "mcu;tools"
                       PASS_REGULAR_EXPRESSION "gen_trial: [^\n]*${file}.toml: [^\n]*${regex}[^\n]*\n[^\n]*negative control ok")
endforeach()
