# SPDX-License-Identifier: MIT
# earshot_add_doctest(NAME <name> SOURCES <src...> LIBS <lib...> [EMBEDDED])
#   A doctest executable registered case by case with ctest. EMBEDDED builds it with the
#   firmware language subset (-fno-exceptions -fno-rtti), so the code under test is the same code.
# Tests compare float results with double references on purpose (linked last so it wins).
add_library(earshot_test_relax INTERFACE)
target_compile_options(earshot_test_relax INTERFACE -Wno-double-promotion -Wno-float-conversion)

function(earshot_add_doctest)
  cmake_parse_arguments(T "EMBEDDED" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} doctest::doctest earshot_warnings earshot_test_support)
  if(T_EMBEDDED)
    target_link_libraries(${T_NAME} PRIVATE earshot_embedded)
    target_compile_definitions(${T_NAME} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
  target_link_libraries(${T_NAME} PRIVATE earshot_test_relax)
  doctest_discover_tests(${T_NAME} TEST_PREFIX "${T_NAME}:")
endfunction()

add_subdirectory(support)
foreach(dir unit audio sil fuzz nomalloc reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Static analysis of firmware/ with clang-tidy's bugprone and performance checks (.clang-tidy),
# once, in the plain Debug build (it reads that build's compile_commands.json).
find_program(EARSHOT_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
if(EARSHOT_CLANG_TIDY AND CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT EARSHOT_SANITIZE AND NOT EARSHOT_FUZZ)
  file(GLOB_RECURSE EARSHOT_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/*.cpp)
  add_test(NAME clang_tidy_firmware
           COMMAND ${EARSHOT_CLANG_TIDY} -p ${CMAKE_BINARY_DIR} --quiet ${EARSHOT_FIRMWARE_SOURCES})
  set_tests_properties(clang_tidy_firmware PROPERTIES LABELS lint TIMEOUT 600)
endif()
