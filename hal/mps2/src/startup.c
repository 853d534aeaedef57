// SPDX-License-Identifier: MIT
// Reset and exception entry for the mps2 boards: vector table, FPU enable, .data/.bss set-up,
// stack painting (for the measured stack high-water mark), C++ constructors, main, exit code.
#include <stdint.h>

#include "board/semihost_c.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;
extern void (*__preinit_array_start[])(void);
extern void (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

int main(void);
void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
// Top of the main stack (linker script); declared as a function so it fits the table's type.
extern void __earshot_initial_sp(void);

// Stack paint pattern; earshot_stack_high_water() counts how much of it was overwritten.
#define EARSHOT_STACK_PAINT 0xC5AC5AC5u

__attribute__((section(".isr_vector"), used)) void (*const earshotVectors[16 + 32])(void) = {
    __earshot_initial_sp, Reset_Handler,
    Default_Handler,    // NMI
    HardFault_Handler,  // HardFault
    Default_Handler,    // MemManage
    Default_Handler,    // BusFault
    Default_Handler,    // UsageFault
    Default_Handler,    // SecureFault (v8-M) / reserved
    0, 0, 0,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMon
    0,
    Default_Handler,  // PendSV
    SysTick_Handler,
    // 32 external interrupts, none used by this firmware.
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler};

// Naked-free C: the only stack in use here is Reset_Handler's own small frame at the top.
void Reset_Handler(void) {
#if defined(__ARM_FP)
    // CPACR: full access to CP10/CP11, before any FP instruction can execute.
    *(volatile uint32_t*)0xE000ED88u |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");
#endif
    // Volatile pointers keep GCC from turning these loops into memcpy/memset calls.
    volatile uint32_t* dst = &_sdata;
    const volatile uint32_t* src = &_sidata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    // Paint the stack below this frame (leave 128 bytes for Reset_Handler itself).
    uint32_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (dst = &_sstack; (uintptr_t)dst < sp - 128u;) {
        *dst++ = EARSHOT_STACK_PAINT;
    }
    for (void (**f)(void) = __preinit_array_start; f < __preinit_array_end; ++f) {
        (*f)();
    }
    for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) {
        (*f)();
    }
    earshot_semihost_exit(main());
}

uint32_t earshot_stack_high_water(void) {
    const uint32_t* p = &_sstack;
    while (p < &_estack && *p == EARSHOT_STACK_PAINT) {
        ++p;
    }
    return (uint32_t)((uintptr_t)&_estack - (uintptr_t)p);
}

uint32_t earshot_stack_reserved(void) { return (uint32_t)((uintptr_t)&_estack - (uintptr_t)&_sstack); }

void HardFault_Handler(void) {
    earshot_semihost_write0("FATAL: HardFault\n");
    earshot_semihost_exit(98);
}

void Default_Handler(void) {
    earshot_semihost_write0("FATAL: unexpected exception\n");
    earshot_semihost_exit(99);
}
