# SPDX-License-Identifier: MIT
# Loop-latency benchmark: the control step over inputs recorded from simulator runs,
# the QP alone, the detectors, CPU share and simulator throughput. Prints figures; never fails
# on timing (exit 1 only if the replay does not reproduce the recorded commands bit for bit).
if(NOT TARGET earshot_sim OR NOT TARGET earshot_app OR NOT TARGET earshot_hal_host)
  message(STATUS "tools/bench/loop: earshot_sim/earshot_app/earshot_hal_host missing, loop_bench not built")
  return()
endif()
# The smoke run uses tiny sizes: it checks the recorded-input replay and the JSON output, never
# the timing.
earshot_add_bench(loop_bench SOURCES loop_bench.cpp
                  LIBS earshot_sim earshot_app earshot_hal_host earshot_testbed earshot_core CLI11::CLI11 nlohmann_json::nlohmann_json
                  SMOKE bench_loop_smoke --ticks 2000 --warmup 100 --field-episodes 2 --paper-trials 1
                        --qp-instances 100 --qp-passes 1 --audio-passes 1 --audio-seconds 2 --sim-trials 1
                        --min-repeats 1 --cold-ticks 10 --evict-kib 64 --json ${CMAKE_CURRENT_BINARY_DIR}/loop_smoke.json)
set_tests_properties(bench_loop_smoke PROPERTIES TIMEOUT 120 FIXTURES_SETUP loop_smoke_json)
# The JSON the smoke run wrote parses and holds every m with a bit-exact replay.
find_program(EARSHOT_BENCH_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(EARSHOT_BENCH_PYTHON3)
  add_test(NAME bench_loop_smoke_json
           COMMAND ${EARSHOT_BENCH_PYTHON3} -c
                   "import json,sys; d=json.load(open(sys.argv[1])); s=d['step']; assert [r['m'] for r in s]==[1,2,4,8,16], s; assert all(r['replay_mismatches']==0 and r['ns']['count']==2000 and r['distinct_inputs']>0 for r in s); assert len(d['qp'])==5 and len(d['audio']['detectors'])==3; print('ok')"
                   ${CMAKE_CURRENT_BINARY_DIR}/loop_smoke.json)
  set_tests_properties(bench_loop_smoke_json PROPERTIES FIXTURES_REQUIRED loop_smoke_json LABELS "bench")
endif()
# A missing scenario directory is a one-line error naming the file, not a crash.
add_test(NAME bench_loop_bad_scenario_dir COMMAND loop_bench --scenario-dir ${CMAKE_CURRENT_BINARY_DIR}/no-such-dir)
set_tests_properties(bench_loop_bad_scenario_dir PROPERTIES LABELS "bench"
                     PASS_REGULAR_EXPRESSION "^loop_bench: [^\n]*no-such-dir/paper-s1\\.toml[^\n]*\n$")
