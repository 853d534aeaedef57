// SPDX-License-Identifier: MIT
// The smallest start-up a firmware linking earshot needs on QEMU mps2 (the approach of the
// repository's hal/mps2 board, without its stack painting): vector table, FPU enable, .data and
// .bss, C++ constructors, main, and main's value as QEMU's exit code (semihosting).
#include <stdint.h>

#include "semihost.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

int main(void);
void Reset_Handler(void);
void Default_Handler(void);

__attribute__((section(".isr_vector"), used)) void (*const consumerVectors[16])(void) = {
    (void (*)(void)) & _estack,
    Reset_Handler,
    Default_Handler,  // NMI
    Default_Handler,  // HardFault
    Default_Handler,  // MemManage
    Default_Handler,  // BusFault
    Default_Handler,  // UsageFault
    Default_Handler,  // SecureFault (v8-M) / reserved
    0,
    0,
    0,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMon
    0,
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick
};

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
    for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) {
        (*f)();
    }
    consumer_semihost_exit(main());
}

void Default_Handler(void) {
    consumer_semihost_write0("FATAL: unexpected exception\n");
    consumer_semihost_exit(99);
}

// The C++ runtime hooks a heap-free, exception-free image needs (-nostartfiles: no crtbegin.o).
void __cxa_pure_virtual(void) {
    consumer_semihost_write0("FATAL: pure virtual call\n");
    consumer_semihost_exit(97);
}
void* __dso_handle = 0;
