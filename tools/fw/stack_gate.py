#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Worst-case main-stack depth of a firmware ELF along its call graph.

usage: stack_gate.py [--objdump T] [--nm T] --objdirs DIR[,DIR...] --limit BYTES FIRMWARE.elf

Inputs: the GCC call graphs (-fcallgraph-info=su: one .ci file per object, frame sizes from
-fstack-usage) found under --objdirs, and the ELF itself. Only functions present in the ELF
(after --gc-sections) count. Functions without a .ci node (newlib, libgcc) are analysed from
their disassembly: push/stmdb/vpush/sub sp give the frame, bl/b.w give the callees.

Indirect calls (GCC's __indirect_call node: virtual port calls, constructor tables) are bounded
conservatively by the deepest function that can be called indirectly in this ELF: every
`virtual` method and every static constructor.

Worst case = deepest path from Reset_Handler (which calls main)
           + deepest path of the maskable handlers (one preemption level: all share priority)
           + deepest path of the fatal handlers (HardFault/Default, which only report and exit)
           + an exception frame per preemption level (26 words with the FP context, 8-aligned).
Recursion (a cycle) or a dynamic frame makes the bound unknown and fails the gate.
Exit 0 within the limit, 1 over it or unbounded, 2 on a tool or input error.
"""
import argparse
import os
import re
import subprocess
import sys

NODE = re.compile(r'^node: \{ title: "([^"]*)" label: "((?:[^"\\]|\\.)*)"')
EDGE = re.compile(r'^edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"')
FRAME = re.compile(r"(\d+) bytes \((static|dynamic|dynamic,bounded)\)")
EXCEPTION_FRAME = 112  # 26 words (R0-R3, R12, LR, PC, xPSR, S0-S15, FPSCR, reserved) + align
MASKABLE_ROOTS = ("SysTick_Handler", "PendSV_Handler", "SVC_Handler")
FATAL_ROOTS = ("HardFault_Handler", "Default_Handler")


def plain(title):
    """Drops GCC's 'file:' qualifier for local functions: the ELF symbol name."""
    return title.rsplit(":", 1)[-1] if ":" in title and not title.startswith("_Z") else title


def load_callgraphs(objdirs):
    frames, kinds, labels, edges, files = {}, {}, {}, {}, 0
    for root in objdirs:
        for dirpath, _dirs, names in os.walk(root):
            for fname in names:
                if not fname.endswith(".ci"):
                    continue
                files += 1
                with open(os.path.join(dirpath, fname), encoding="utf-8", errors="replace") as f:
                    for line in f:
                        m = NODE.match(line)
                        if m:
                            title, label = m.group(1), m.group(2)
                            name = plain(title)
                            fm = FRAME.search(label)
                            if fm:
                                size = int(fm.group(1))
                                frames[name] = max(frames.get(name, 0), size)
                                if fm.group(2) != "static":
                                    kinds[name] = fm.group(2)
                            labels.setdefault(name, label.split("\\n")[0])
                            continue
                        m = EDGE.match(line)
                        if m:
                            edges.setdefault(plain(m.group(1)), set()).add(plain(m.group(2)))
    return frames, kinds, labels, edges, files


def elf_functions(nm, elf):
    """Function symbols of the ELF, and the aliases (names sharing one address)."""
    out = subprocess.run([nm, elf], check=True, capture_output=True, text=True).stdout
    funcs, by_addr = set(), {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TtWw":
            funcs.add(parts[2])
            by_addr.setdefault(parts[0], []).append(parts[2])
    aliases = {n: names for names in by_addr.values() for n in names if len(names) > 1}
    return funcs, aliases


FUNC_HEADER = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
PUSH = re.compile(r"\b(push|stmdb)(?:\.w)?\s+(?:sp!,\s*)?\{([^}]*)\}")
VPUSH = re.compile(r"\bvpush\s+\{([^}]*)\}")
SUBSP = re.compile(r"\bsub(?:\.w|w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
CALL = re.compile(r"\b(bl|b\.w|b)\s+[0-9a-f]+ <([^>+]+)>")
INDIRECT = re.compile(r"\bblx\s+r\d+")


def count_regs(reglist):
    n = 0
    for part in reglist.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
        elif part:
            n += 1
    return n


def disassembly_frames(objdump, elf, wanted):
    """Frame size and callees of functions that have no .ci node, from the ELF's disassembly."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True, capture_output=True,
                         text=True).stdout
    frames, edges, indirect, current = {}, {}, set(), None
    for line in out.splitlines():
        m = FUNC_HEADER.match(line)
        if m:
            current = m.group(1) if m.group(1) in wanted else None
            if current:
                frames[current], edges[current] = 0, set()
            continue
        if current is None:
            continue
        m = PUSH.search(line)
        if m:
            frames[current] += 4 * count_regs(m.group(2))
        m = VPUSH.search(line)
        if m:
            regs = m.group(1)
            frames[current] += (8 if "d" in regs else 4) * count_regs(regs.replace("d", "r").replace("s", "r"))
        m = SUBSP.search(line)
        if m:
            frames[current] += int(m.group(1))
        m = CALL.search(line)
        if m and m.group(2) != current:
            edges[current].add(m.group(2))
        if INDIRECT.search(line):
            indirect.add(current)
    return frames, edges, indirect


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objdump", default="arm-none-eabi-objdump")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--objdirs", required=True)
    parser.add_argument("--limit", type=int, required=True)
    parser.add_argument("elf")
    args = parser.parse_args()
    objdirs = [d for d in args.objdirs.split(",") if d]
    try:
        in_elf, aliases = elf_functions(args.nm, args.elf)
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"stack_gate: {args.elf}: cannot list functions with {args.nm}: {err}", file=sys.stderr)
        return 2
    frames, kinds, labels, edges, nfiles = load_callgraphs(objdirs)
    if nfiles == 0:
        print(f"stack_gate: {args.elf}: no .ci call-graph files under {args.objdirs} "
              "(build with -fstack-usage -fcallgraph-info=su)", file=sys.stderr)
        return 2
    missing = {f for f in in_elf if f not in frames}
    try:
        dframes, dedges, dindirect = disassembly_frames(args.objdump, args.elf, missing)
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"stack_gate: {args.elf}: cannot disassemble with {args.objdump}: {err}", file=sys.stderr)
        return 2
    for name in missing:
        frames[name] = dframes.get(name, 0)
        edges[name] = set(dedges.get(name, set()))
        if name in dindirect:
            edges[name].add("__indirect_call")
    # An alias (e.g. a weak handler aliased to Default_Handler) has the frame and callees of
    # the function it names.
    for name in in_elf:
        for other in aliases.get(name, ()):
            if other != name and other in frames and frames.get(other, 0) >= frames.get(name, 0):
                frames[name] = frames[other]
                edges[name] = set(edges.get(name, set())) | set(edges.get(other, set())) - {name}
    indirect_targets = sorted(f for f in in_elf if labels.get(f, "").startswith("virtual ")
                              or f.startswith("_GLOBAL__sub_I_") or f == "__cxa_pure_virtual")

    memo, problems = {}, []

    def depth(fn, stack):
        if fn in memo:
            return memo[fn]
        if fn in stack:
            problems.append("recursion: " + " -> ".join(stack[stack.index(fn):] + [fn]))
            return 0, [fn]
        if fn != "__indirect_call" and fn not in in_elf:
            return 0, []  # inlined, removed, or a builtin GCC expanded in place
        if fn in kinds:
            problems.append(f"{fn}: {kinds[fn]} stack frame")
        own = 0 if fn == "__indirect_call" else frames.get(fn, 0)
        callees = indirect_targets if fn == "__indirect_call" else sorted(edges.get(fn, ()))
        best, best_path = 0, []
        for callee in callees:
            d, p = depth(callee, stack + [fn])
            if d > best:
                best, best_path = d, p
        memo[fn] = (own + best, [fn] + best_path)
        return memo[fn]

    if "Reset_Handler" not in in_elf:
        print(f"stack_gate: {args.elf}: no Reset_Handler in the ELF", file=sys.stderr)
        return 2
    main_depth, main_path = depth("Reset_Handler", [])
    isr = max((depth(r, []) for r in MASKABLE_ROOTS if r in in_elf), default=(0, []))
    fatal = max((depth(r, []) for r in FATAL_ROOTS if r in in_elf), default=(0, []))
    levels = (1 if isr[0] or isr[1] else 0) + (1 if fatal[1] else 0)
    total = main_depth + isr[0] + fatal[0] + levels * EXCEPTION_FRAME

    def show(path):
        return " -> ".join(f"{p}[{0 if p == '__indirect_call' else frames.get(p, 0)}]" for p in path)

    print(f"stack worst case {args.elf}")
    print(f"  thread (Reset_Handler -> main): {main_depth} B: {show(main_path)}")
    print(f"  + maskable interrupt: {isr[0]} B: {show(isr[1]) or '(none)'}")
    print(f"  + fatal handler: {fatal[0]} B: {show(fatal[1]) or '(none)'}")
    print(f"  + {levels} exception frame(s) x {EXCEPTION_FRAME} B")
    print(f"  = {total} B of {args.limit} B; {len(in_elf)} functions, {len(in_elf) - len(missing)} from .su/.ci, "
          f"{len(missing)} from disassembly; indirect calls bounded by {len(indirect_targets)} candidates")
    if problems:
        for p in sorted(set(problems)):
            print(f"  UNBOUNDED: {p}")
        print(f"stack gate FAILED for {args.elf}: bound unknown")
        return 1
    if total > args.limit:
        print(f"stack gate FAILED for {args.elf}: {total} B > {args.limit} B")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
