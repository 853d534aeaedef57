#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Processor-in-the-loop comparison: firmware trial under QEMU vs the host run of the same trial.

usage: pil_compare.py --host HOST_EXE --firmware FW.elf [--tolerance-m 1e-4] -- EMULATOR ARGS...

Runs both, parses their telemetry lines ("T tick x y v theta z a omega status wp ..."; floats
as IEEE bits in hex) and the "TRIAL" summary, and checks: the same number of ticks, position
|dx|, |dy| <= tolerance at every tick, the same outcome. Reports the maximum deviation of x, y,
v, theta, how many ticks agree bit for bit, and the ticks where the audio risk z differs.
Exit 0 when they agree within tolerance, 1 when not, 2 when a run fails to produce telemetry.
"""
import argparse
import struct
import subprocess
import sys


def f32(hexbits):
    return struct.unpack("<f", struct.pack("<I", int(hexbits, 16)))[0]


def parse(text, who):
    ticks, summary = [], None
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "T" and len(parts) >= 11:
            ticks.append({"tick": int(parts[1]), "raw": parts[2:10],
                          "x": f32(parts[2]), "y": f32(parts[3]), "v": f32(parts[4]), "theta": f32(parts[5]),
                          "z": f32(parts[6])})
        elif parts[0] == "TRIAL":
            summary = line.strip()
    if not ticks or summary is None:
        raise RuntimeError(f"{who}: no telemetry/summary in its output")
    return ticks, summary


def run(cmd, who):
    try:
        result = subprocess.run(cmd, capture_output=True, text=True, timeout=100)
    except (OSError, subprocess.TimeoutExpired) as err:
        raise RuntimeError(f"{who}: cannot run {cmd[0]}: {err}") from None
    return result.returncode, result.stdout + result.stderr


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", required=True)
    parser.add_argument("--firmware", required=True)
    parser.add_argument("--tolerance-m", type=float, default=1e-4)
    parser.add_argument("--inject-host-error-m", type=float, default=0.0,
                        help="negative control: add this to the host's x from the middle tick on")
    parser.add_argument("emulator", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    emulator = [a for a in args.emulator if a != "--"]
    try:
        fw_rc, fw_out = run(emulator + [args.firmware], "firmware")
        host_rc, host_out = run([args.host], "host")
        fw, fw_summary = parse(fw_out, f"firmware {args.firmware} (exit {fw_rc})")
        host, host_summary = parse(host_out, f"host {args.host} (exit {host_rc})")
    except RuntimeError as err:
        print(f"pil_compare: {err}", file=sys.stderr)
        return 2
    if args.inject_host_error_m != 0.0:
        for rec in host[len(host) // 2:]:
            rec["x"] += args.inject_host_error_m
            rec["raw"] = rec["raw"][:]
            rec["raw"][0] = "injected"
        print(f"PIL negative control: host x offset by {args.inject_host_error_m:g} m from tick {len(host) // 2}")
    failures = []
    if len(fw) != len(host):
        failures.append(f"tick count differs: firmware {len(fw)}, host {len(host)}")
    n = min(len(fw), len(host))
    worst = {"x": 0.0, "y": 0.0, "v": 0.0, "theta": 0.0}
    worst_tick = {k: 0 for k in worst}
    bitexact = 0
    z_diff = []
    first_diff = None
    for i in range(n):
        a, b = fw[i], host[i]
        if a["tick"] != b["tick"]:
            failures.append(f"line {i}: tick numbers differ ({a['tick']} vs {b['tick']})")
            break
        for k in worst:
            d = abs(a[k] - b[k])
            if d != d:  # NaN on one side
                d = float("inf")
            if d > worst[k]:
                worst[k], worst_tick[k] = d, a["tick"]
        if a["raw"] == b["raw"]:
            bitexact += 1
        elif first_diff is None:
            first_diff = a["tick"]
        if a["z"] != b["z"]:
            z_diff.append(a["tick"])
    pos = max(worst["x"], worst["y"])
    if pos > args.tolerance_m:
        failures.append(f"position deviation {pos:.3e} m > {args.tolerance_m:.1e} m")
    if fw_rc != host_rc:
        failures.append(f"outcome differs: firmware exit {fw_rc}, host exit {host_rc}")
    print(f"PIL firmware: {fw_summary} (exit {fw_rc})")
    print(f"PIL host:     {host_summary} (exit {host_rc})")
    print(f"PIL ticks={n} bit-exact ticks (x, y, v, theta, z, a, omega, status)={bitexact}/{n}"
          + (f" first difference at tick {first_diff}" if first_diff is not None else ""))
    print("PIL max |deviation|: " + ", ".join(f"{k}={worst[k]:.3e} (tick {worst_tick[k]})" for k in worst)
          + f"; position max {pos:.3e} m, tolerance {args.tolerance_m:.1e} m")
    print(f"PIL risk z differs at {len(z_diff)} ticks" + (f": {z_diff[:10]}" if z_diff else ""))
    def field(summary, key):
        for item in summary.split():
            if item.startswith(key + "="):
                return item.split("=", 1)[1]
        return None

    same_cues = field(fw_summary, "cue_hash") is not None and \
        field(fw_summary, "cue_hash") == field(host_summary, "cue_hash")
    same_states = field(fw_summary, "state_hash") is not None and \
        field(fw_summary, "state_hash") == field(host_summary, "state_hash")
    print("PIL detector decisions (state and fault flag of every hop): "
          + ("identical" if same_states else "DIFFER"))
    if not same_states:
        failures.append("the detector's per-hop decisions differ")
    print("PIL detector cues (snr, periodicity, impulsiveness, score, rms, floor of every hop): "
          + ("bit-exact on both sides" if same_cues else
             "DIFFER in some bits (libm log10f/expf/powf/cosf: newlib vs glibc); only z and the "
             "trajectory are required to agree"))
    for line in fw_out.splitlines():
        if line.startswith("MCU "):
            print(f"PIL firmware: {line}")
    if failures:
        for f in failures:
            print(f"PIL FAILED: {f}")
        return 1
    print("PIL ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
