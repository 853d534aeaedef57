# SPDX-License-Identifier: MIT
add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/testbed/CMakeLists.txt)
  add_subdirectory(testbed)
endif()
