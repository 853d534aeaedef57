# SPDX-License-Identifier: MIT
# Monte Carlo throughput: paper-s2, all three controllers. Prints figures; never fails on timing.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE earshot_sim earshot_warnings)
target_compile_definitions(bench_sim PRIVATE EARSHOT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")
add_test(NAME bench_sim_smoke COMMAND bench_sim --trials 4)
