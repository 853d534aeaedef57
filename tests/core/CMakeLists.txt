# SPDX-License-Identifier: MIT
# firmware/core, one executable per area, built with the firmware language subset (EMBEDDED).
earshot_add_doctest(NAME core_math SOURCES math/test_math.cpp math/test_saturate.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_container SOURCES container/test_vector.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_timing SOURCES timing/test_control_period.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_cbf SOURCES cbf/test_barrier.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_qp SOURCES qp/test_qp.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_audio SOURCES audio/test_features.cpp audio/test_detectors.cpp audio/test_ring.cpp
                    audio/test_fail_safe.cpp LIBS earshot_core
                    EMBEDDED)
# Direction of arrival: the FFT, GCC-PHAT and the bearing estimator against double-precision
# oracles (analytic fractional delays, plane waves over the array geometry).
set(_doa audio/test_fft.cpp audio/test_gcc_phat.cpp audio/test_bearing_estimator.cpp)
earshot_add_doctest(NAME core_doa SOURCES ${_doa} LIBS earshot_core EMBEDDED)
set(_safety safety/test_safety_filter.cpp safety/test_walls.cpp safety/test_relaxation.cpp safety/test_recovery.cpp
    safety/test_inflation_governor.cpp safety/test_deadlock_resolver.cpp safety/test_obstacle_selection.cpp
    safety/test_physical_fallback.cpp safety/test_row_culling.cpp safety/test_robust_margin.cpp)
earshot_add_doctest(NAME core_safety SOURCES ${_safety} safety/test_noalloc.cpp LIBS earshot_core EMBEDDED)
# Route planning (tangents, the planning map, the planner) and the scheduled nominal law, against
# double-precision oracles.
set(_nav nav/test_tangent.cpp nav/test_planning_map.cpp nav/test_route_planner.cpp)
earshot_add_doctest(NAME core_nav SOURCES ${_nav} LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME core_control SOURCES control/test_scheduled_law.cpp LIBS earshot_core EMBEDDED)
# Long double-precision reference loops (the QP oracle sweep is 1.7 M instances): optimise them
# even in Debug so ctest stays quick.
set_source_files_properties(qp/test_qp.cpp audio/test_features.cpp audio/test_detectors.cpp ${_doa} ${_safety}
                            timing/test_control_period.cpp ${_nav} control/test_scheduled_law.cpp
                            PROPERTIES COMPILE_OPTIONS "-O2")

# firmware/core stays pure: no HAL, host I/O, heap or exception machinery in its sources.
add_test(NAME core_purity
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/firmware/core
                 -P ${PROJECT_SOURCE_DIR}/tools/cmake/check_core_purity.cmake)
add_test(NAME core_purity_negative_control
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/purity_negative
                 -P ${PROJECT_SOURCE_DIR}/tools/cmake/check_core_purity.cmake)
set_tests_properties(core_purity_negative_control PROPERTIES WILL_FAIL TRUE)
