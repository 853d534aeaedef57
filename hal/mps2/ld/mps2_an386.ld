/* SPDX-License-Identifier: MIT */
/* QEMU mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7): code in ZBT SSRAM1 at 0, data in
   SSRAM2/3 at 0x20000000. QEMU gives 4 MiB of each; the footprint gates (tools/fw/size_gate.py)
   hold the firmware to 64 KiB flash and 16 KiB static RAM, the size of a small real part. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld
