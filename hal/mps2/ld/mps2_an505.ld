/* SPDX-License-Identifier: MIT */
/* QEMU mps2-an505 (Cortex-M33, boots Secure): the Secure aliases of SSRAM1 and SSRAM2/3. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x10000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x38000000, LENGTH = 4M
}
INCLUDE sections.ld
