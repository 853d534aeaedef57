# SPDX-License-Identifier: MIT
# Cortex-M4F with FPv4-SP on QEMU mps2-an386 (25 MHz system clock).
set(EARSHOT_CPU_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16")
set(EARSHOT_QEMU_MACHINE mps2-an386)
set(EARSHOT_MEMORY_SCRIPT mps2_an386.ld)
set(EARSHOT_CPU_HZ 25000000)
