# SPDX-License-Identifier: MIT
find_package(CLI11 REQUIRED)
add_executable(audio_bench audio_bench.cpp)
target_include_directories(audio_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(audio_bench PRIVATE earshot_core CLI11::CLI11 earshot_warnings)
target_compile_options(audio_bench PRIVATE -Wno-double-promotion)
# Smoke run so the benchmark cannot rot; it never fails on timing.
add_test(NAME bench_audio_smoke COMMAND audio_bench --seconds 1 --passes 1)
