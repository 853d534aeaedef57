# SPDX-License-Identifier: MIT
# Host half of the processor-in-the-loop test, built natively by the mcu-* presets through
# ExternalProject (hal/mps2/CMakeLists.txt): the simulator's audio renderer, the trial
# generator step, and the host run of the same trial code. Not part of the host presets.
cmake_minimum_required(VERSION 3.25)
project(earshot_pil_host LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(EARSHOT_SOURCE_DIR "" CACHE PATH "Earshot source tree")
set(EARSHOT_PIL_SCENARIO "" CACHE FILEPATH "Scenario the trial is generated from")
set(EARSHOT_PIL_GEN_DIR "" CACHE PATH "Where the generated trial data goes (shared with the firmware)")
set(EARSHOT_PYTHON3 /usr/bin/python3 CACHE FILEPATH "")

include(${EARSHOT_SOURCE_DIR}/tools/cmake/EarshotFlags.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_subdirectory(${EARSHOT_SOURCE_DIR}/firmware/core core)
# The port interfaces (as hal/CMakeLists.txt defines them; hal/host is not needed here).
add_library(earshot_hal_api INTERFACE)
target_include_directories(earshot_hal_api INTERFACE ${EARSHOT_SOURCE_DIR}/hal/include)
target_link_libraries(earshot_hal_api INTERFACE earshot_core)
add_subdirectory(${EARSHOT_SOURCE_DIR}/firmware/app app)
add_subdirectory(${EARSHOT_SOURCE_DIR}/firmware/testbed testbed)

add_executable(pil-render-audio render_audio.cpp ${EARSHOT_SOURCE_DIR}/sim_host/src/jackhammer_synth.cpp
               ${EARSHOT_SOURCE_DIR}/hal/host/src/atomic_file.cpp)
target_include_directories(pil-render-audio PRIVATE ${EARSHOT_SOURCE_DIR}/sim_host/include
                           ${EARSHOT_SOURCE_DIR}/hal/host/include)
target_link_libraries(pil-render-audio PRIVATE earshot_warnings)

set(gen ${EARSHOT_PIL_GEN_DIR})
add_custom_command(
  OUTPUT ${gen}/trial_data.hpp ${gen}/trial_clip.S ${gen}/trial_clip.raw
  COMMAND ${EARSHOT_PYTHON3} ${EARSHOT_SOURCE_DIR}/tools/fw/gen_trial.py --scenario ${EARSHOT_PIL_SCENARIO}
          --out-dir ${gen} --render-tool $<TARGET_FILE:pil-render-audio>
  DEPENDS ${EARSHOT_SOURCE_DIR}/tools/fw/gen_trial.py ${EARSHOT_PIL_SCENARIO} pil-render-audio
  COMMENT "Generating the firmware trial from ${EARSHOT_PIL_SCENARIO}"
  VERBATIM)
add_custom_target(pil-trial-data ALL DEPENDS ${gen}/trial_data.hpp ${gen}/trial_clip.S ${gen}/trial_clip.raw)

earshot_add_trial_library(NAME pil-trial GEN_DIR ${gen} DEPENDS pil-trial-data)
add_executable(pil-host-trial host_trial.cpp)
target_link_libraries(pil-host-trial PRIVATE pil-trial earshot_testbed earshot_app earshot_core earshot_hal_api
                      earshot_warnings earshot_embedded)

# The route PIL twin: the route digests of the Cortex-M route benchmark, built natively.
add_executable(pil-host-route host_route.cpp)
target_link_libraries(pil-host-route PRIVATE earshot_testbed earshot_app earshot_core earshot_hal_api earshot_warnings
                      earshot_embedded)
