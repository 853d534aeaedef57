# SPDX-License-Identifier: MIT
# The Python module `earshot` (docs/python.md): pybind11 bindings of the product's own libraries
# (earshot_core, earshot_app, earshot_sim, earshot_sweep) for Debian's python3, plus the pure
# Python package around them. The package is assembled in <build>/python/earshot, so
# PYTHONPATH=<build>/python imports it from the build tree.
#
# Built only for unsanitised host builds: an ASan/UBSan (or libFuzzer) extension cannot be loaded
# into Debian's uninstrumented python3. Without pybind11-dev or python3-dev it is skipped with a
# message, and so are its tests.
if(EARSHOT_SANITIZE OR EARSHOT_FUZZ)
  message(STATUS "earshot Python module: skipped (sanitiser or fuzz build)")
  return()
endif()
if(NOT TARGET earshot_sim OR NOT TARGET earshot_sweep)
  message(STATUS "earshot Python module: skipped (no earshot_sim / earshot_sweep)")
  return()
endif()

# Debian's python3, not whatever python3 comes first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "earshot Python module: skipped (needs Debian's pybind11-dev and python3-dev)")
  return()
endif()
message(STATUS "earshot Python module: pybind11 ${pybind11_VERSION}, ${Python3_EXECUTABLE}")

# The static libraries the module links are compiled position independent. That changes how code
# and data are addressed, not any float operation (IEEE, -ffp-contract=off): earshot-sim's JSON,
# tables and traces and earshot-sweep's JSON are byte-identical with and without it.
foreach(lib earshot_core earshot_app earshot_hal_host earshot_hal_host_audio earshot_hal_host_alsa earshot_hal_host_mujoco
            earshot_sim earshot_sweep)
  if(TARGET ${lib})
    set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()

set(EARSHOT_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/earshot)
pybind11_add_module(earshot_python MODULE NO_EXTRAS src/module.cpp src/filter_bindings.cpp src/qp_bindings.cpp
                    src/audio_bindings.cpp src/sim_bindings.cpp src/sweep_bindings.cpp)
# NO_EXTRAS: no LTO and no stripping (the product's objects are linked as they are built).
set_target_properties(earshot_python PROPERTIES OUTPUT_NAME _earshot LIBRARY_OUTPUT_DIRECTORY ${EARSHOT_PY_PACKAGE})
target_include_directories(earshot_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(earshot_python PRIVATE EARSHOT_VERSION="${PROJECT_VERSION}")
# Host code: exceptions and RTTI (pybind11 needs both); never earshot_embedded.
target_link_libraries(earshot_python PRIVATE earshot_sweep earshot_sim earshot_app earshot_core earshot_warnings)

# The pure Python part of the package, copied next to the extension (re-copied when it changes).
file(GLOB EARSHOT_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/earshot/*.py)
foreach(src ${EARSHOT_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${EARSHOT_PY_PACKAGE}/${name} COPYONLY)
endforeach()

# Tests (Debian's python3-pytest) and the examples, from the build tree. pytest's cache is off
# and every output goes to pytest's tmp_path (under the build tree: --basetemp), so a run leaves
# nothing in the source tree or in /tmp.
set(_py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg"
            "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig"
            "EARSHOT_SIM=$<TARGET_FILE:earshot-sim>" "EARSHOT_SWEEP=$<TARGET_FILE:earshot-sweep>"
            "EARSHOT_SCENARIOS=${PROJECT_SOURCE_DIR}/sim_host/scenarios")
file(GLOB EARSHOT_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
foreach(test ${EARSHOT_PY_TESTS})
  get_filename_component(name ${test} NAME_WE)
  add_test(NAME python:${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${name} ${test})
  set_tests_properties(python:${name} PROPERTIES ENVIRONMENT "${_py_env}" LABELS python TIMEOUT 300)
endforeach()
foreach(example quickstart study)
  add_test(NAME python:example_${example}
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${example}.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/examples/${example})
  set_tests_properties(python:example_${example} PROPERTIES ENVIRONMENT "${_py_env}" LABELS python TIMEOUT 300)
endforeach()
