# SPDX-License-Identifier: MIT
# earshot_add_doctest(NAME <name> SOURCES <src...> LIBS <lib...> [EMBEDDED])
#   A doctest executable registered case by case with ctest. EMBEDDED builds it with the
#   firmware language subset (-fno-exceptions -fno-rtti), so the code under test is the same code.
# Tests compare float results with double references on purpose (linked last so it wins).
add_library(earshot_test_relax INTERFACE)
target_compile_options(earshot_test_relax INTERFACE -Wno-double-promotion -Wno-float-conversion)

function(earshot_add_doctest)
  cmake_parse_arguments(T "EMBEDDED" "NAME" "SOURCES;LIBS" ${ARGN})
  # ctest's test discovery splits a name at ';', and each half then runs no case and passes.
  foreach(src ${T_SOURCES})
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${src} bad REGEX "TEST_CASE\\(\"[^\"]*;")
    if(bad)
      message(FATAL_ERROR "${src}: a doctest name contains ';' (ctest would not run it): ${bad}")
    endif()
  endforeach()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} doctest::doctest earshot_warnings earshot_test_support)
  if(T_EMBEDDED)
    target_link_libraries(${T_NAME} PRIVATE earshot_embedded)
    target_compile_definitions(${T_NAME} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
  target_link_libraries(${T_NAME} PRIVATE earshot_test_relax)
  doctest_discover_tests(${T_NAME} TEST_PREFIX "${T_NAME}:")
endfunction()

# Debian's python3 (tools/deps installs the modules the scripts need there).
find_program(EARSHOT_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# The folders mirror the code: core/<area>, app, hal/host, sim; fakes holds the port fakes and
# support the shared oracles and helpers; fuzz the libFuzzer targets (host-fuzz preset only).
add_subdirectory(support)
add_subdirectory(fakes)
foreach(dir core app hal sim fuzz dds)
  add_subdirectory(${dir})
endforeach()
# The installed package used from outside the tree (Release builds: host-release).
add_subdirectory(install)

# The include rules of the layers (docs/architecture.md) over the whole tree, and a negative
# control: a fixture tree that breaks every rule must be rejected with each violation named.
if(EARSHOT_DEBIAN_PYTHON)
  add_test(NAME include_rules COMMAND ${EARSHOT_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_includes.py
                                      --root ${PROJECT_SOURCE_DIR})
  add_test(NAME include_rules_negative_control
           COMMAND ${EARSHOT_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tools/fw/expect_gate_failure.py --
                   ${EARSHOT_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_includes.py --strict
                   --root ${CMAKE_CURRENT_SOURCE_DIR}/support/layering)
  set_tests_properties(include_rules_negative_control PROPERTIES PASS_REGULAR_EXPRESSION
                       "check_includes: 13 files checked, 18 violations\n[^\n]*negative control ok")
  set_tests_properties(include_rules include_rules_negative_control PROPERTIES LABELS lint)
endif()

# The tree stays formatted as .clang-format says (once, in the plain Debug build).
find_program(EARSHOT_CLANG_FORMAT NAMES clang-format clang-format-14)
if(EARSHOT_CLANG_FORMAT AND CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT EARSHOT_SANITIZE AND NOT EARSHOT_FUZZ)
  file(GLOB_RECURSE EARSHOT_FORMATTED_SOURCES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/firmware/*.cpp ${PROJECT_SOURCE_DIR}/firmware/*.hpp
       ${PROJECT_SOURCE_DIR}/hal/*.cpp ${PROJECT_SOURCE_DIR}/hal/*.hpp ${PROJECT_SOURCE_DIR}/hal/*.h
       ${PROJECT_SOURCE_DIR}/hal/*.c ${PROJECT_SOURCE_DIR}/sim_host/*.cpp ${PROJECT_SOURCE_DIR}/sim_host/*.hpp
       ${PROJECT_SOURCE_DIR}/tools/*.cpp ${PROJECT_SOURCE_DIR}/tools/*.hpp
       ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
       ${PROJECT_SOURCE_DIR}/examples/*.cpp ${PROJECT_SOURCE_DIR}/examples/*.hpp
       ${PROJECT_SOURCE_DIR}/examples/*.c ${PROJECT_SOURCE_DIR}/examples/*.h
       ${PROJECT_SOURCE_DIR}/python/*.cpp ${PROJECT_SOURCE_DIR}/python/*.hpp)
  add_test(NAME clang_format COMMAND ${EARSHOT_CLANG_FORMAT} --dry-run --Werror ${EARSHOT_FORMATTED_SOURCES})
  set_tests_properties(clang_format PROPERTIES LABELS lint TIMEOUT 300)
endif()

# Static analysis of firmware/ with clang-tidy's bugprone and performance checks (.clang-tidy),
# once, in the plain Debug build (it reads that build's compile_commands.json).
find_program(EARSHOT_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
if(EARSHOT_CLANG_TIDY AND CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT EARSHOT_SANITIZE AND NOT EARSHOT_FUZZ)
  # The product code; firmware/testbed builds only in the cross and PIL builds, so this build's
  # compile_commands.json does not describe it (the mcu presets compile it with -Werror).
  file(GLOB_RECURSE EARSHOT_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/core/*.cpp
       ${PROJECT_SOURCE_DIR}/firmware/app/*.cpp)
  add_test(NAME clang_tidy_firmware
           COMMAND ${EARSHOT_CLANG_TIDY} -p ${CMAKE_BINARY_DIR} --quiet ${EARSHOT_FIRMWARE_SOURCES})
  set_tests_properties(clang_tidy_firmware PROPERTIES LABELS lint TIMEOUT 600)
endif()
