# SPDX-License-Identifier: MIT
# Port interfaces (header-only) and the implementation library chosen per build.
add_library(earshot_hal_api INTERFACE)
target_include_directories(earshot_hal_api INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(earshot_hal_api INTERFACE earshot_core)

if(CMAKE_CROSSCOMPILING)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mps2/CMakeLists.txt)
    add_subdirectory(mps2)
  endif()
else()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/host/CMakeLists.txt)
    add_subdirectory(host)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
    add_subdirectory(dds)
  endif()
endif()
