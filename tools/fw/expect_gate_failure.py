#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Negative control for the gates: runs a gate command and passes only if it reports a
violation (exit 1). A gate that passes, or that fails to run (exit 2, crash), fails this test,
so a broken gate script cannot hide behind WILL_FAIL.

usage: expect_gate_failure.py -- GATE COMMAND...
"""
import subprocess
import sys


def main():
    argv = sys.argv[1:]
    if argv and argv[0] == "--":
        argv = argv[1:]
    if not argv:
        print("expect_gate_failure: no gate command given", file=sys.stderr)
        return 2
    result = subprocess.run(argv, capture_output=True, text=True)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    if result.returncode == 1:
        print("negative control ok: the gate caught the violation")
        return 0
    print(f"negative control FAILED: the gate exited {result.returncode}, expected 1 (violation found)")
    return 1


if __name__ == "__main__":
    sys.exit(main())
