# SPDX-License-Identifier: MIT
# The mps2 board (QEMU an386 / an500 / an505): startup, linker scripts, semihosting console and
# exit code, SysTick instruction counter, clip-fed audio DMA ring, board mains. The mains link the
# portable test bed (firmware/testbed): the on-target plant, the obstacle fields, the PIL trial.
# Every firmware ELF is run under QEMU by ctest (CMAKE_CROSSCOMPILING_EMULATOR) and checked by
# the symbol, footprint and stack gates in tools/fw/.
find_program(EARSHOT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(EARSHOT_FW_TOOLS ${PROJECT_SOURCE_DIR}/tools/fw)
set(EARSHOT_LD_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ld)

# Gate limits, in bytes.
set(EARSHOT_FLASH_LIMIT 98304 CACHE STRING "Flash budget: text + data, excluding .audio_clip")
set(EARSHOT_RAM_LIMIT 32768 CACHE STRING "Static RAM budget: data + bss")
set(EARSHOT_STACK_LIMIT 4096 CACHE STRING "Worst-case main stack along the call graph")

add_library(earshot_board_mps2 OBJECT src/startup.c src/runtime.cpp)
target_include_directories(earshot_board_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(earshot_board_mps2 PUBLIC EARSHOT_CPU_HZ=${EARSHOT_CPU_HZ}u)
target_link_libraries(earshot_board_mps2 PUBLIC earshot_testbed earshot_hal_api earshot_core
                      PRIVATE earshot_warnings earshot_embedded)

# The top level calls enable_testing() only after hal/ is added, so tests defined here would be
# lost: every add_test/set_tests_properties is deferred to the end of the top-level directory
# (arguments captured now; write a list value with '|' between its items, e.g. labels).
function(_earshot_defer_top)
  set(code "cmake_language(DEFER DIRECTORY [==[${PROJECT_SOURCE_DIR}]==] CALL")
  foreach(arg IN LISTS ARGN)
    string(REPLACE "|" ";" arg "${arg}")
    string(APPEND code " [==[${arg}]==]")
  endforeach()
  cmake_language(EVAL CODE "${code})")
endfunction()

# Object directories whose .su/.ci files describe the code linked into a firmware.
function(_earshot_object_dirs out_var)
  set(dirs "")
  foreach(tgt IN LISTS ARGN)
    if(TARGET ${tgt})
      get_target_property(bin ${tgt} BINARY_DIR)
      list(APPEND dirs ${bin}/CMakeFiles/${tgt}.dir)
    endif()
  endforeach()
  set(${out_var} "${dirs}" PARENT_SCOPE)
endfunction()

# earshot_add_firmware(NAME n SOURCES ... [LIBS ...] [LABELS ...] [RUN] [NO_GATES] [WILL_FAIL_GATES])
#  RUN: add a ctest that runs the ELF under QEMU (pass = exit code 0).
#  Gates (unless NO_GATES): n.gate.symbols, n.gate.size, n.gate.stack.
#  WILL_FAIL_GATES: a negative control: each gate test passes only if the gate finds a violation.
function(earshot_add_firmware)
  cmake_parse_arguments(FW "RUN;NO_GATES;WILL_FAIL_GATES" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  set(name ${FW_NAME})
  add_executable(${name} ${FW_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX .elf)
  target_link_libraries(${name} PRIVATE earshot_board_mps2 ${FW_LIBS} earshot_core earshot_warnings
                        earshot_embedded)
  target_link_options(${name} PRIVATE -L${EARSHOT_LD_DIR} -T${EARSHOT_MEMORY_SCRIPT}
                      -Wl,-Map=$<TARGET_FILE:${name}>.map -Wl,--print-memory-usage)
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS
               ${EARSHOT_LD_DIR}/${EARSHOT_MEMORY_SCRIPT} ${EARSHOT_LD_DIR}/sections.ld)
  if(FW_RUN)
    _earshot_defer_top(add_test NAME ${name}.run COMMAND ${name})
    _earshot_defer_top(set_tests_properties ${name}.run PROPERTIES LABELS "mcu|run|${FW_LABELS}" TIMEOUT 60)
  endif()
  if(FW_NO_GATES)
    return()
  endif()
  _earshot_object_dirs(objdirs ${name} earshot_board_mps2 earshot_testbed earshot_core earshot_app ${FW_LIBS})
  list(JOIN objdirs "," objdirs_arg)
  set(elf $<TARGET_FILE:${name}>)
  # A negative control runs each gate through expect_gate_failure.py: it passes only when the
  # gate reports a violation (exit 1), never when the gate itself breaks.
  set(prefix "")
  if(FW_WILL_FAIL_GATES)
    set(prefix ${EARSHOT_PYTHON3} ${EARSHOT_FW_TOOLS}/expect_gate_failure.py --)
  endif()
  _earshot_defer_top(add_test NAME ${name}.gate.symbols
           COMMAND ${prefix} ${EARSHOT_PYTHON3} ${EARSHOT_FW_TOOLS}/symbol_gate.py --nm ${CMAKE_NM} ${elf})
  _earshot_defer_top(add_test NAME ${name}.gate.size
           COMMAND ${prefix} ${EARSHOT_PYTHON3} ${EARSHOT_FW_TOOLS}/size_gate.py --readelf arm-none-eabi-readelf
                   --flash-limit ${EARSHOT_FLASH_LIMIT} --ram-limit ${EARSHOT_RAM_LIMIT} ${elf})
  _earshot_defer_top(add_test NAME ${name}.gate.stack
           COMMAND ${prefix} ${EARSHOT_PYTHON3} ${EARSHOT_FW_TOOLS}/stack_gate.py --objdump arm-none-eabi-objdump
                   --nm ${CMAKE_NM} --objdirs ${objdirs_arg} --limit ${EARSHOT_STACK_LIMIT} ${elf})
  _earshot_defer_top(set_tests_properties ${name}.gate.symbols ${name}.gate.size ${name}.gate.stack
                     PROPERTIES LABELS "mcu|gate|${FW_LABELS}" TIMEOUT 60)
endfunction()

# Smallest image: proves startup, FPU enable, semihosting and the exit code.
earshot_add_firmware(NAME fw_hello SOURCES src/main_hello.cpp RUN)
# Instructions per control tick (ControlLoop::tick and SafetyFilter::step) for 2/4/8/16
# obstacles (SysTick, -icount shift=0).
earshot_add_firmware(NAME fw_bench_filter SOURCES src/main_bench_filter.cpp LIBS earshot_app RUN LABELS bench)
# Instructions per control step and per control tick for m = 1, 2, 4, 8, 16 obstacles over the
# host loop benchmark's obstacle fields (firmware/testbed). Prints figures only.
earshot_add_firmware(NAME fw_bench_loop SOURCES src/main_bench_loop.cpp LIBS earshot_app RUN LABELS bench)
# Route planning and "-plus" ticks over walled sites (16 obstacles, 8 walls), in instructions.
earshot_add_firmware(NAME fw_bench_route SOURCES src/main_bench_route.cpp LIBS earshot_app RUN LABELS bench)
# Bearing estimator (CompactBearingEstimator) instructions per second of 4-channel 16 kHz audio,
# alone and with the RobustDetector on channel 0, over a plane wave synthesised on the target.
earshot_add_firmware(NAME fw_bench_doa SOURCES src/main_bench_doa.cpp RUN LABELS bench)
# Negative control for the gates: links malloc/new, a 40 KiB bss array, 100 KiB of code-side
# constants and a 5 KiB stack frame, so every gate must report a violation on it.
earshot_add_firmware(NAME fw_gate_canary SOURCES src/main_gate_canary.cpp WILL_FAIL_GATES)
target_compile_options(fw_gate_canary PRIVATE -Wno-error)
# The linker script provides no heap start (`end`), so a real firmware that mallocs fails to
# link; the canary gets one so that it links and the gates can be shown to catch it.
target_link_options(fw_gate_canary PRIVATE -Wl,--defsym=end=_ebss)

# --- The fixed paper-s2 trial, generated from the scenario the host simulator reads. ---------
# A native host build (ExternalProject, tests/pil/host) renders the scenario's audio with the
# simulator's own synthesiser, runs tools/fw/gen_trial.py into ${EARSHOT_PIL_GEN_DIR}, and
# builds the host reference run of the same trial for the PIL test (tests/pil).
set(EARSHOT_PIL_SCENARIO ${PROJECT_SOURCE_DIR}/sim_host/scenarios/paper-s2.toml
    CACHE FILEPATH "Scenario compiled into the firmware trial")
set(EARSHOT_PIL_GEN_DIR ${CMAKE_BINARY_DIR}/pil-host/gen)
set(EARSHOT_PIL_HOST_DIR ${CMAKE_BINARY_DIR}/pil-host)
set(EARSHOT_PIL_HOST_TRIAL ${EARSHOT_PIL_HOST_DIR}/pil-host-trial)
if(NOT EXISTS ${EARSHOT_PIL_SCENARIO})
  message(WARNING "hal/mps2: ${EARSHOT_PIL_SCENARIO} does not exist: the trial firmware, the audio "
                  "benchmark and the PIL test are not built")
  return()
endif()
# tests/pil (added later from the top level) registers the PIL test against these.
set_property(GLOBAL PROPERTY EARSHOT_PIL_HOST_TRIAL ${EARSHOT_PIL_HOST_TRIAL})
set_property(GLOBAL PROPERTY EARSHOT_PIL_HOST_ROUTE ${EARSHOT_PIL_HOST_DIR}/pil-host-route)

include(ExternalProject)
ExternalProject_Add(pil_host
  SOURCE_DIR ${PROJECT_SOURCE_DIR}/tests/pil/host
  BINARY_DIR ${EARSHOT_PIL_HOST_DIR}
  CMAKE_GENERATOR Ninja
  CMAKE_ARGS -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=Release
             "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" -DEARSHOT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
             -DEARSHOT_PIL_SCENARIO=${EARSHOT_PIL_SCENARIO} -DEARSHOT_PIL_GEN_DIR=${EARSHOT_PIL_GEN_DIR}
             -DEARSHOT_PYTHON3=${EARSHOT_PYTHON3} -DCMAKE_RUNTIME_OUTPUT_DIRECTORY=${EARSHOT_PIL_HOST_DIR}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${EARSHOT_PIL_GEN_DIR}/trial_data.hpp ${EARSHOT_PIL_GEN_DIR}/trial_clip.S
                   ${EARSHOT_PIL_GEN_DIR}/trial_clip.raw ${EARSHOT_PIL_HOST_TRIAL}
                   ${EARSHOT_PIL_HOST_DIR}/pil-host-route)

enable_language(ASM)

# The trial runner, data and clip (firmware/testbed), shared by the trial firmware and the audio
# benchmark.
earshot_add_trial_library(NAME earshot_trial_mps2 GEN_DIR ${EARSHOT_PIL_GEN_DIR} DEPENDS pil_host)

# The paper-s2 trial under QEMU (pass = goal reached, never inside an obstacle, no faults).
earshot_add_firmware(NAME fw_trial SOURCES src/main_trial.cpp LIBS earshot_trial_mps2 earshot_app RUN)
# RobustDetector instructions per second of 16 kHz audio.
earshot_add_firmware(NAME fw_bench_audio SOURCES src/main_bench_audio.cpp LIBS earshot_trial_mps2 RUN
                     LABELS bench)
