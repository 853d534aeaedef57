# SPDX-License-Identifier: MIT
# ctest script: fails if any firmware/core source includes a HAL, host-I/O or heap facility, or
# uses exceptions, RTTI or dynamic Eigen types. Run: cmake -DROOT=firmware/core -P this-file
file(GLOB_RECURSE sources ${ROOT}/*.hpp ${ROOT}/*.cpp ${ROOT}/*.h)
set(forbidden
  "#include *[<\"]hal/" "#include *[<\"]sim/" "#include *<iostream>" "#include *<cstdio>"
  "#include *<stdio.h>" "#include *<vector>" "#include *<string>" "#include *<map>"
  "#include *<memory>" "#include *<functional>" "#include *<thread>" "#include *<chrono>"
  "#include *<fstream>" "#include *<sstream>" "#include *<stdexcept>"
  "[^_a-zA-Z]malloc *\\(" "[^_a-zA-Z]free *\\(" "[^_a-zA-Z]new +[A-Za-z_]" "[^_a-zA-Z]throw[ ;(]"
  "[^_a-zA-Z]try *\\{" "dynamic_cast" "typeid" "Eigen::Dynamic" "MatrixXf" "VectorXf" "printf")
set(failures 0)
foreach(f IN LISTS sources)
  file(READ ${f} text)
  # Comments may say anything: strip // and /* */ comments before matching.
  string(REGEX REPLACE "//[^\n]*" "" text "${text}")
  string(REGEX REPLACE "/\\*([^*]|\\*+[^*/])*\\*+/" "" text "${text}")
  foreach(pattern IN LISTS forbidden)
    if(text MATCHES "${pattern}")
      message(SEND_ERROR "${f}: forbidden in firmware/core: '${CMAKE_MATCH_0}'")
      math(EXPR failures "${failures} + 1")
    endif()
  endforeach()
endforeach()
list(LENGTH sources n)
if(n EQUAL 0)
  message(FATAL_ERROR "no sources found under ${ROOT}")
endif()
message(STATUS "checked ${n} firmware/core files: ${failures} violations")
