# SPDX-License-Identifier: MIT
# Cortex-M33 with FPv5-SP on QEMU mps2-an505 (boots Secure; 20 MHz system clock).
set(EARSHOT_CPU_FLAGS "-mcpu=cortex-m33 -mfpu=fpv5-sp-d16")
set(EARSHOT_QEMU_MACHINE mps2-an505)
set(EARSHOT_MEMORY_SCRIPT mps2_an505.ld)
set(EARSHOT_CPU_HZ 20000000)
