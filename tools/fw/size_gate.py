#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Footprint gate for a firmware ELF: flash (text + data) and static RAM (data + bss).

usage: size_gate.py [--readelf arm-none-eabi-readelf] --flash-limit BYTES --ram-limit BYTES ELF

From the ELF's section headers (allocated sections only):
  text  = read-only loaded sections (vectors, code, constants, exidx, init arrays)
  data  = writable loaded sections (.data: initial values stored in flash, copied to RAM)
  bss   = writable NOBITS sections except .stack
  audio = .audio_clip: the embedded test-audio clip, reported on its own line, not counted
  stack = .stack: the reserved main stack, reported (its worst case is the stack gate's job)
flash = text + data must be <= flash limit; RAM = data + bss must be <= RAM limit.
Exit 0 within budget, 1 over budget, 2 on a tool or input error.
"""
import argparse
import re
import subprocess
import sys

SECTION = re.compile(r"^\s*\[\s*\d+\]\s+(\S+)\s+(\S+)\s+([0-9a-f]+)\s+([0-9a-f]+)\s+([0-9a-f]+)\s+\S+\s+(\S*)\s")


def sections(readelf, elf):
    out = subprocess.run([readelf, "-S", "-W", elf], check=True, capture_output=True, text=True).stdout
    result = []
    for line in out.splitlines():
        m = SECTION.match(line)
        if m:
            name, kind, _addr, _off, size, flags = m.groups()
            result.append((name, kind, int(size, 16), flags))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--readelf", default="arm-none-eabi-readelf")
    parser.add_argument("--flash-limit", type=int, required=True)
    parser.add_argument("--ram-limit", type=int, required=True)
    parser.add_argument("elf")
    args = parser.parse_args()
    try:
        secs = sections(args.readelf, args.elf)
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"size_gate: {args.elf}: cannot read sections with {args.readelf}: {err}", file=sys.stderr)
        return 2
    if not secs:
        print(f"size_gate: {args.elf}: no sections found (not an ELF?)", file=sys.stderr)
        return 2
    text = data = bss = audio = stack = 0
    for name, kind, size, flags in secs:
        if "A" not in flags or size == 0:
            continue
        if name == ".audio_clip":
            audio += size
        elif name == ".stack":
            stack += size
        elif kind == "NOBITS":
            bss += size
        elif "W" in flags:
            data += size
        else:
            text += size
    flash = text + data
    ram = data + bss
    flash_ok = flash <= args.flash_limit
    ram_ok = ram <= args.ram_limit
    print(f"footprint {args.elf}")
    print(f"  flash text+data = {text} + {data} = {flash} B of {args.flash_limit} B "
          f"({100.0 * flash / args.flash_limit:.1f} %) {'ok' if flash_ok else 'OVER BUDGET'}")
    print(f"  audio clip (.audio_clip, own section, not counted) = {audio} B")
    print(f"  static RAM data+bss = {data} + {bss} = {ram} B of {args.ram_limit} B "
          f"({100.0 * ram / args.ram_limit:.1f} %) {'ok' if ram_ok else 'OVER BUDGET'}")
    print(f"  main stack reserved (.stack, not static RAM; worst case from the stack gate) = {stack} B")
    if not (flash_ok and ram_ok):
        print(f"size gate FAILED for {args.elf}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
