# SPDX-License-Identifier: MIT
# Benchmarks print figures; they never fail on timing. Each also gets a short ctest smoke run.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# earshot_add_bench(<name> SOURCES <src...> LIBS <lib...> SMOKE <test> [<args...>])
#   A benchmark executable (bench/common on its include path, its own folder too) and its smoke
#   test <test>, run with <args...>.
function(earshot_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS;SMOKE" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/bench/common)
  target_link_libraries(${name} PRIVATE ${B_LIBS} earshot_warnings)
  # Timings are doubles; the firmware types they measure are floats.
  target_compile_options(${name} PRIVATE -Wno-double-promotion)
  target_compile_definitions(${name} PRIVATE EARSHOT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")
  list(POP_FRONT B_SMOKE test)
  add_test(NAME ${test} COMMAND ${name} ${B_SMOKE})
  set_tests_properties(${test} PROPERTIES LABELS "bench")
endfunction()

foreach(dir qp audio sim loop plant)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
