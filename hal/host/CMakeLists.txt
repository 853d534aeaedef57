# SPDX-License-Identifier: MIT
# Host implementations of the HAL ports (simulated plant, file audio, CSV telemetry).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/audio/CMakeLists.txt)
  add_subdirectory(audio)
endif()

file(GLOB EARSHOT_HAL_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(EARSHOT_HAL_HOST_SOURCES)
  add_library(earshot_hal_host STATIC ${EARSHOT_HAL_HOST_SOURCES})
  target_include_directories(earshot_hal_host PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(earshot_hal_host PUBLIC earshot_hal_api earshot_core
                        PRIVATE $<BUILD_INTERFACE:earshot_warnings>)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/CMakeLists.txt)
  add_subdirectory(mujoco)  # after earshot_hal_host, which it links
endif()
