// SPDX-License-Identifier: MIT
#pragma once
// ARM semihosting (bkpt 0xAB), as QEMU implements it: console output and the exit code.
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

static inline int consumer_semihost_call(int op, const void* arg) {
    register int r0 __asm__("r0") = op;
    register const void* r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/// SYS_WRITE0: a NUL-terminated string to the host console.
static inline void consumer_semihost_write0(const char* text) { consumer_semihost_call(0x04, text); }

/// SYS_EXIT_EXTENDED: QEMU exits with `code` (plain SYS_EXIT only reports pass/fail on AArch32).
__attribute__((noreturn)) static inline void consumer_semihost_exit(int code) {
    const uint32_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, (uint32_t)code};
    consumer_semihost_call(0x20, block);
    for (;;) {}
}

#ifdef __cplusplus
}
#endif
