# SPDX-License-Identifier: MIT
earshot_add_doctest(NAME unit_qp SOURCES test_qp.cpp LIBS earshot_core EMBEDDED)
# The oracle sweep is 1.7 M instances: optimise it even in Debug so ctest stays quick.
set_source_files_properties(test_qp.cpp PROPERTIES COMPILE_OPTIONS "-O2")
earshot_add_doctest(NAME unit_barrier SOURCES test_barrier.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME unit_math SOURCES test_math.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME unit_filter SOURCES test_filter.cpp LIBS earshot_core EMBEDDED)
set_source_files_properties(test_filter.cpp PROPERTIES COMPILE_OPTIONS "-O2")
earshot_add_doctest(NAME unit_noalloc SOURCES test_noalloc.cpp LIBS earshot_core EMBEDDED)

# firmware/core stays pure: no HAL, host I/O, heap or exception machinery in its sources.
add_test(NAME core_purity
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/firmware/core
                 -P ${PROJECT_SOURCE_DIR}/tools/cmake/check_core_purity.cmake)
add_test(NAME core_purity_negative_control
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/purity_negative
                 -P ${PROJECT_SOURCE_DIR}/tools/cmake/check_core_purity.cmake)
set_tests_properties(core_purity_negative_control PROPERTIES WILL_FAIL TRUE)
earshot_add_doctest(NAME unit_beyond SOURCES test_beyond.cpp LIBS earshot_core EMBEDDED)
set_source_files_properties(test_beyond.cpp PROPERTIES COMPILE_OPTIONS "-O2")
