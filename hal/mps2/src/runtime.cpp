// SPDX-License-Identifier: MIT
// C++ runtime hooks for a heap-free, exception-free image. A pure virtual call is a programming
// error: report it and stop with a distinct exit code instead of std::terminate (which would
// link abort and the exception runtime).
#include "board/semihost_c.h"

extern "C" void __cxa_pure_virtual() {
    earshot_semihost_write0("FATAL: pure virtual call\n");
    earshot_semihost_exit(97);
}

// -nostartfiles: no crtbegin.o, so provide the DSO handle static destructors would refer to.
extern "C" {
void* __dso_handle = nullptr;
}
