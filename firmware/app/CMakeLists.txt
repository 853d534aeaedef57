# SPDX-License-Identifier: MIT
# The control loop: composes the pure core with the HAL ports. Firmware rules apply (no heap,
# no exceptions, no printf, float); it builds unchanged for the host SIL and for Cortex-M.
add_library(earshot_app STATIC src/control_loop.cpp src/external_nominal.cpp src/filter_stage.cpp src/loop_config.cpp src/loop_stats.cpp src/odometry_monitor.cpp
            src/risk_sample.cpp src/route_stage.cpp src/state_estimator.cpp src/tick_output.cpp)
target_include_directories(earshot_app PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(earshot_app PUBLIC earshot_core earshot_hal_api PRIVATE $<BUILD_INTERFACE:earshot_warnings>
                      $<BUILD_INTERFACE:earshot_embedded>)
target_compile_options(earshot_app PRIVATE -fstack-usage)
