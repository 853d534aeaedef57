# SPDX-License-Identifier: MIT
# Cross toolchain for the Earshot firmware: arm-none-eabi-gcc 12 + newlib-nano, run on QEMU mps2.
# Select the core with -DEARSHOT_MCU=cortex-m4|cortex-m7|cortex-m33 (the mcu-* presets do this);
# the per-core settings (CPU flags, QEMU machine, memory map, clocks) live in tools/cmake/Mcu*.cmake.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
# try_compile cannot link a bare-metal executable without our linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

set(EARSHOT_MCU cortex-m4 CACHE STRING "Target core: cortex-m4 | cortex-m7 | cortex-m33")
set_property(CACHE EARSHOT_MCU PROPERTY STRINGS cortex-m4 cortex-m7 cortex-m33)
# try_compile projects re-read this file; hand them the selection.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES EARSHOT_MCU)

if(EARSHOT_MCU STREQUAL "cortex-m4")
  include(${CMAKE_CURRENT_LIST_DIR}/McuCortexM4.cmake)
elseif(EARSHOT_MCU STREQUAL "cortex-m7")
  include(${CMAKE_CURRENT_LIST_DIR}/McuCortexM7.cmake)
elseif(EARSHOT_MCU STREQUAL "cortex-m33")
  include(${CMAKE_CURRENT_LIST_DIR}/McuCortexM33.cmake)
else()
  message(FATAL_ERROR "EARSHOT_MCU='${EARSHOT_MCU}' is not one of cortex-m4, cortex-m7, cortex-m33")
endif()

set(_earshot_mcu_flags "${EARSHOT_CPU_FLAGS} -mthumb -mfloat-abi=hard")
# -fstack-usage/-fcallgraph-info=su feed the worst-case stack gate (tools/fw/stack_gate.py).
set(_earshot_common
    "${_earshot_mcu_flags} -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno -fstack-usage -fcallgraph-info=su")
set(CMAKE_C_FLAGS_INIT "${_earshot_common}")
set(CMAKE_CXX_FLAGS_INIT
    "${_earshot_common} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${_earshot_mcu_flags}")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${_earshot_mcu_flags} --specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,--gc-sections -Wl,--no-warn-rwx-segments")

# ctest runs every firmware test through QEMU; the exit code is the value main() returned.
# -icount shift=0: one guest instruction = 1 ns of virtual time, so SysTick counts instructions
# deterministically; sleep=off lets WFI skip ahead to the next timer event instead of waiting.
find_program(EARSHOT_QEMU qemu-system-arm REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR
    ${EARSHOT_QEMU} -M ${EARSHOT_QEMU_MACHINE} -nographic -monitor none -serial none
    -icount shift=0,sleep=off
    -chardev stdio,id=sh0,mux=off -semihosting-config enable=on,target=native,chardev=sh0
    -kernel)

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
