#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""ctest: earshot-sim detect end to end (CSV layout, stdout/--csv, raw stdin, bad input errors,
live capture with --alsa through alsa-lib's file plugin, no sound card needed)."""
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


def check_alsa(a, samples, wav_rows):
    """--alsa DEVICE: a capture device defined in an ALSA configuration of its own (ALSA_CONFIG_PATH,
    no system or user file): alsa-lib's file plugin over a null device, with the tone as its
    input file. The rows must be the WAV's rows exactly."""
    raw = os.path.join(a.workdir, "alsa-in.raw")
    with open(raw, "wb") as f:
        f.write(struct.pack("<%dh" % len(samples), *samples))
    conf = os.path.join(a.workdir, "asound.conf")
    with open(conf, "w") as f:
        f.write('pcm.earshot_test { type file; slave.pcm { type null }; file "/dev/null"; infile "%s"; format "raw" }\n'
                % raw)
    env = dict(os.environ, ALSA_CONFIG_PATH=conf)
    seconds = len(samples) / 16000

    def detect(*args):
        return subprocess.run([a.sim, "detect"] + list(args), capture_output=True, text=True, env=env)

    # Exactly one of FILE and --alsa: one line, exit 2, nothing on stdout.
    for args, reason in ((["x.wav", "--alsa", "earshot_test"], "not both"), ([], "--alsa DEVICE")):
        r = detect(*args)
        if r.returncode != 2 or r.stderr.count("\n") != 1 or reason not in r.stderr or r.stdout:
            fail("detect %s: %d %r" % (" ".join(args), r.returncode, r.stderr))
    for args, reason in ((["--alsa", "earshot_test", "--seconds", "0"], "--seconds"),
                         (["--alsa", "earshot_test", "--seconds", "nan"], "--seconds"),
                         ([os.path.join(a.workdir, "tone.wav"), "--seconds", "2"], "--seconds requires --alsa")):
        r = detect(*args)
        if r.returncode != 2 or r.stderr.count("\n") != 1 or reason not in r.stderr:
            fail("detect %s: %d %r" % (" ".join(args), r.returncode, r.stderr))

    out = os.path.join(a.workdir, "alsa.csv")
    r = detect("--alsa", "earshot_test", "--seconds", "%g" % seconds, "--csv", out)
    if "built without ALSA" in r.stderr:
        print("detect CLI: this earshot-sim has no ALSA; --alsa checks skipped")
        return
    if r.returncode != 0:
        fail("--alsa: exit %d: %s" % (r.returncode, r.stderr))
    if open(out).read().splitlines() != wav_rows:
        fail("--alsa rows differ from the WAV rows")
    if (r.stderr.count("\n") != 1 or "ALSA device 'earshot_test'" not in r.stderr
            or "%.3f s of audio at 16000 Hz" % seconds not in r.stderr
            or "0 overruns (0 samples missing)" not in r.stderr):
        fail("--alsa summary line: %r" % r.stderr)

    # A missing device or a bad capture setting: one line naming the device, no CSV.
    for args, reason in ((["--alsa", "no_such_device"], "ALSA device 'no_such_device': cannot open for capture"),
                         (["--alsa", "earshot_test", "--channels", "9"], "ALSA device 'earshot_test': 9 channels"),
                         (["--alsa", "earshot_test", "--rate", "96000"], "--rate 96000 Hz")):
        bad = os.path.join(a.workdir, "alsa-bad.csv")
        r = detect(*args, "--seconds", "1", "--csv", bad)
        if r.returncode == 0 or r.stderr.count("\n") != 1 or reason not in r.stderr:
            fail("detect %s: %d %r" % (" ".join(args), r.returncode, r.stderr))
        if os.path.exists(bad) or any(f.startswith("alsa-bad.csv") for f in os.listdir(a.workdir)):
            fail("detect %s: output written" % " ".join(args))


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
    check_alsa(a, samples, stdout_rows)
    print("detect CLI: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
