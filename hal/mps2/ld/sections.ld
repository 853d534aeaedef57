/* SPDX-License-Identifier: MIT */
/* Section layout shared by every mps2 board. The stack sits at the bottom of RAM so an overflow
   runs off the start of RAM into unmapped memory (a fault) instead of into .data/.bss. */
ENTRY(Reset_Handler)

/* Reserved main stack. The static worst case (tools/fw/stack_gate.py) must stay <= 4 KiB;
   the reservation is twice that so a gate failure is a report, not a silent corruption. */
EARSHOT_STACK_SIZE = DEFINED(EARSHOT_STACK_SIZE) ? EARSHOT_STACK_SIZE : 8K;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
    KEEP(*(.init))
    KEEP(*(.fini))
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > FLASH
  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array*))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH
  .fini_array :
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array*))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _sstack = .;
    . = . + EARSHOT_STACK_SIZE;
    . = ALIGN(8);
    _estack = .;
    __earshot_initial_sp = .;
  } > RAM

  _sidata = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sbss = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  /* Test-audio clip (PCM in flash), kept apart so the flash gate can report it on its own line,
     and last, after the .data load image, so code + initialised data stay contiguous: a real
     board streams audio from a microphone and ships no clip. */
  .audio_clip :
  {
    . = ALIGN(4);
    KEEP(*(.audio_clip*))
    . = ALIGN(4);
  } > FLASH

  /* No heap: nothing may call _sbrk (tools/fw/symbol_gate.py), so `end` is not provided. */

}
