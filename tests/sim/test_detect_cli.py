#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""ctest: earshot-sim detect end to end (CSV layout, stdout/--csv, raw stdin, bad input errors)."""
import argparse
import math
import os
import struct
import subprocess
import sys
import wave


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    wav = os.path.join(a.workdir, "tone.wav")
    rate = 16000
    samples = [int(8000 * math.sin(2 * math.pi * 440 * i / rate)) for i in range(rate * 2)]
    with wave.open(wav, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(struct.pack("<%dh" % len(samples), *samples))

    for det in ("paper", "robust", "energy"):
        out = os.path.join(a.workdir, det + ".csv")
        r = subprocess.run([a.sim, "detect", wav, "--detector", det, "--csv", out], capture_output=True, text=True)
        if r.returncode != 0:
            fail("%s: exit %d: %s" % (det, r.returncode, r.stderr))
        lines = open(out).read().splitlines()
        if not lines[0].startswith("time_s,state,"):
            fail("header: " + lines[0])
        if len(lines) - 1 != 2 * rate // 64:
            fail("%s: %d rows, expected %d" % (det, len(lines) - 1, 2 * rate // 64))
        first = lines[1].split(",")
        if abs(float(first[0]) - 0.004) > 1e-9 or first[1] not in ("0", "1"):
            fail("first row " + lines[1])
        last = lines[-1].split(",")
        if abs(float(last[0]) - 2.0) > 1e-9:
            fail("last time " + last[0])
        if "ON" not in r.stderr or "transitions" not in r.stderr or r.stderr.count("\n") != 1:
            fail("summary line: " + r.stderr)
        if any(f.endswith(".tmp") for f in os.listdir(a.workdir) if "tmp." in f):
            fail("temp file left behind")

    # Without --csv the CSV goes to stdout.
    r = subprocess.run([a.sim, "detect", wav], capture_output=True, text=True)
    if r.returncode != 0 or not r.stdout.startswith("time_s,state,"):
        fail("stdout CSV: " + r.stderr)
    stdout_rows = r.stdout.splitlines()

    # Raw PCM on stdin gives the same rows as the WAV.
    raw = struct.pack("<%dh" % len(samples), *samples)
    r = subprocess.run([a.sim, "detect", "-", "--rate", "16000", "--format", "s16le"], input=raw, capture_output=True)
    if r.returncode != 0:
        fail("raw stdin: " + r.stderr.decode())
    if r.stdout.decode().splitlines() != stdout_rows:
        fail("raw stdin rows differ from the WAV rows")

    # Bad input: one line, naming the file, non-zero exit, no output file.
    bad = {
        "missing": os.path.join(a.workdir, "missing.wav"),
        "empty": os.path.join(a.workdir, "empty.wav"),
        "truncated": os.path.join(a.workdir, "truncated.wav"),
        "unsupported": os.path.join(a.workdir, "text.wav"),
    }
    open(bad["empty"], "wb").close()
    open(bad["truncated"], "wb").write(open(wav, "rb").read()[:3000])
    open(bad["unsupported"], "w").write("not audio\n")
    for reason, path in bad.items():
        out = os.path.join(a.workdir, "bad-%s.csv" % reason)
        r = subprocess.run([a.sim, "detect", path, "--csv", out], capture_output=True, text=True)
        if r.returncode == 0:
            fail("%s: exit 0" % reason)
        if r.stderr.count("\n") != 1 or path not in r.stderr:
            fail("%s: error is not one line naming the file: %r" % (reason, r.stderr))
        if reason != "missing" and reason not in r.stderr:
            fail("%s: reason missing: %r" % (reason, r.stderr))
        if os.path.exists(out):
            fail("%s: output written" % reason)
    r = subprocess.run([a.sim, "detect", wav, "--detector", "magic"], capture_output=True, text=True)
    if r.returncode == 0 or r.stderr.count("\n") != 1:
        fail("bad --detector: %r" % r.stderr)
    r = subprocess.run([a.sim, "detect", "-", "--format", "mp3"], input=b"", capture_output=True)
    if r.returncode == 0:
        fail("bad --format accepted")
    print("detect CLI: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
