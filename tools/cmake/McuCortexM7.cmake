# SPDX-License-Identifier: MIT
# Cortex-M7 with FPv5 (double precision unit; the firmware uses single precision only) on QEMU
# mps2-an500 (25 MHz system clock). Same memory map as AN386.
set(EARSHOT_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16")
set(EARSHOT_QEMU_MACHINE mps2-an500)
set(EARSHOT_MEMORY_SCRIPT mps2_an386.ld)
set(EARSHOT_CPU_HZ 25000000)
