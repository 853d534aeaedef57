# SPDX-License-Identifier: MIT
earshot_add_bench(qp_bench SOURCES qp_bench.cpp
                  LIBS earshot_core earshot_hal_host CLI11::CLI11 nlohmann_json::nlohmann_json
                  SMOKE bench_qp_smoke --instances 200 --passes 1)
