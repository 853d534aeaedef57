# SPDX-License-Identifier: MIT
# Benchmarks print figures; they never fail on timing. Each also gets a short ctest smoke run.
foreach(dir qp audio sim loop)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
