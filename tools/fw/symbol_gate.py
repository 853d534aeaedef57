#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Fails if a firmware ELF links the heap, the exception runtime or abort.

usage: symbol_gate.py [--nm arm-none-eabi-nm] FIRMWARE.elf

Checks every symbol (defined or undefined) in the ELF's symbol table, mangled, against the
forbidden list below and prints each offender with its demangled name. Exit 0 clean, 1 when a
forbidden symbol is present, 2 on a usage or tool error (one line naming the file).
"""
import argparse
import subprocess
import sys

FORBIDDEN_EXACT = {
    "malloc", "free", "calloc", "realloc", "memalign", "posix_memalign", "aligned_alloc",
    "_malloc_r", "_free_r", "_calloc_r", "_realloc_r", "_memalign_r", "_sbrk", "_sbrk_r",
    "abort", "__cxa_atexit", "__aeabi_atexit", "atexit",
}
FORBIDDEN_PREFIXES = (
    "_Znw", "_Zna",      # operator new, new[]
    "_Zdl", "_Zda",      # operator delete, delete[]
    "__cxa_",            # exception runtime (throw, catch, rethrow, guards, ...)
    "__gxx_personality", "_Unwind_", "__aeabi_unwind_cpp_pr",
    "_ZSt9terminate", "_ZN10__cxxabiv1",
)
# The board defines this itself (report + distinct exit code) so a pure virtual call never
# reaches std::terminate; it is not part of the exception runtime.
ALLOWED = {"__cxa_pure_virtual"}


def forbidden(name):
    if name in ALLOWED:
        return False
    return name in FORBIDDEN_EXACT or name.startswith(FORBIDDEN_PREFIXES)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("elf")
    args = parser.parse_args()
    try:
        out = subprocess.run([args.nm, args.elf], check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"symbol_gate: {args.elf}: cannot read symbols with {args.nm}: {err}", file=sys.stderr)
        return 2
    names = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2:
            names.append((parts[-2], parts[-1]))
    if not names:
        print(f"symbol_gate: {args.elf}: no symbols (stripped ELF?)", file=sys.stderr)
        return 2
    bad = sorted({(kind, name) for kind, name in names if forbidden(name)}, key=lambda x: x[1])
    if bad:
        demangled = subprocess.run(["c++filt"], input="\n".join(n for _, n in bad), capture_output=True,
                                   text=True).stdout.splitlines()
        for (kind, name), pretty in zip(bad, demangled + [""] * len(bad)):
            print(f"FORBIDDEN {kind} {name}  ({pretty})")
        print(f"symbol gate FAILED for {args.elf}: {len(bad)} forbidden symbol(s) "
              "(heap, exceptions, abort, atexit)")
        return 1
    print(f"symbol gate ok for {args.elf}: {len(names)} symbols, none of malloc/free/_sbrk/"
          "operator new/delete/__cxa_*/unwind/abort")
    return 0


if __name__ == "__main__":
    sys.exit(main())
