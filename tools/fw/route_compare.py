#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Route PIL comparison: the route benchmark under QEMU vs its host twin, bit for bit.

usage: route_compare.py --host HOST_EXE --firmware FW.elf [--inject-host-difference] -- EMULATOR ARGS...

Runs both and compares their "RP" (plan: site, status, points, length, last point) and "RE"
(episode: ticks, outcome, route status, final state) lines, floats as IEEE bits in hex. Exit 0
when every line is identical, 1 when any differs or one run has lines the other lacks, 2 when a
run cannot be started or prints no digest. --inject-host-difference flips the last bit of the
host's first plan length (the negative control).
"""
import argparse
import subprocess
import sys


def digest_lines(text):
    return [line.strip() for line in text.splitlines() if line.startswith(("RP ", "RE "))]


def run(cmd, who):
    try:
        result = subprocess.run(cmd, capture_output=True, text=True, timeout=280)
    except (OSError, subprocess.TimeoutExpired) as err:
        print(f"route_compare: {who}: cannot run {cmd[0]}: {err}", file=sys.stderr)
        sys.exit(2)
    lines = digest_lines(result.stdout + result.stderr)
    if not lines:
        print(f"route_compare: {who}: no RP/RE digest lines in its output (exit {result.returncode})",
              file=sys.stderr)
        sys.exit(2)
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", required=True)
    parser.add_argument("--firmware", required=True)
    parser.add_argument("--inject-host-difference", action="store_true")
    parser.add_argument("emulator", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    emulator = [a for a in args.emulator if a != "--"]
    firmware = run(emulator + [args.firmware], "firmware")
    host = run([args.host], "host")
    if args.inject_host_difference:
        parts = host[0].split()
        parts[4] = f"{int(parts[4], 16) ^ 1:08x}"
        host[0] = " ".join(parts)
    differ = [(f, h) for f, h in zip(firmware, host) if f != h]
    plans = sum(1 for line in host if line.startswith("RP "))
    episodes = sum(1 for line in host if line.startswith("RE "))
    if len(firmware) != len(host) or differ:
        print(f"route_compare: FAILED: {len(firmware)} firmware / {len(host)} host digest lines, "
              f"{len(differ)} differ", file=sys.stderr)
        for f, h in differ[:5]:
            print(f"  firmware: {f}\n  host:     {h}", file=sys.stderr)
        return 1
    print(f"route_compare: {plans} plans and {episodes} episodes identical bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
