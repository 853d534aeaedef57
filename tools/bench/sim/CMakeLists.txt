# SPDX-License-Identifier: MIT
# Monte Carlo throughput: paper-s2, all three controllers.
earshot_add_bench(bench_sim SOURCES bench_sim.cpp LIBS earshot_sim SMOKE bench_sim_smoke --trials 4)
