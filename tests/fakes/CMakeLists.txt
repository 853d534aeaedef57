# SPDX-License-Identifier: MIT
# Fakes of the HAL ports for the tests: clocks, actuator, odometry, telemetry and audio sources.
# Product code never links this library.
add_library(earshot_test_fakes STATIC src/timeline_audio_source.cpp)
target_include_directories(earshot_test_fakes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(earshot_test_fakes PUBLIC earshot_hal_api earshot_core PRIVATE earshot_warnings)
