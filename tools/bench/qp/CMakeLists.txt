# SPDX-License-Identifier: MIT
find_package(CLI11 REQUIRED)
add_executable(qp_bench qp_bench.cpp)
target_include_directories(qp_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(qp_bench PRIVATE earshot_core CLI11::CLI11 earshot_warnings)
target_compile_options(qp_bench PRIVATE -Wno-double-promotion)
# Smoke run so the benchmark cannot rot; it never fails on timing.
add_test(NAME bench_qp_smoke COMMAND qp_bench --instances 200 --passes 1)
