#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""ctest: earshot-sim bearing end to end (the report, the JSON and its summary recomputed from
its own trial records, a recording as the source, bad flags and files: one line, exit 2,
nothing on stdout, no output file written)."""
import argparse
import json
import math
import os
import subprocess
import sys
import wave


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def write_wav(path, rate, seconds):
    """A 20 Hz train of decaying 2 kHz clicks, 16-bit mono."""
    n = int(rate * seconds)
    frames = bytearray()
    for i in range(n):
        k = i % (rate // 20)
        v = 0.5 * math.exp(-k / (0.004 * rate)) * math.sin(2 * math.pi * 2000 * k / rate)
        frames += int(v * 32767).to_bytes(2, "little", signed=True)
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(bytes(frames))


def stats(errors):
    e = sorted(errors)
    n = len(e)
    median = e[n // 2] if n % 2 else 0.5 * (e[n // 2 - 1] + e[n // 2])
    return median, e[max(math.ceil(0.9 * n), 1) - 1], e[-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    for f in os.listdir(a.workdir):
        os.remove(os.path.join(a.workdir, f))

    def bearing(*args):
        return subprocess.run([a.sim, "bearing"] + list(args), capture_output=True, text=True)

    wav8k = os.path.join(a.workdir, "clicks-8k.wav")
    wav16k = os.path.join(a.workdir, "clicks-16k.wav")
    write_wav(wav8k, 8000, 1.0)
    write_wav(wav16k, 16000, 1.0)
    out = os.path.join(a.workdir, "out.json")
    with open(out, "w") as f:
        f.write("old")

    # Bad flags and files: one line naming the problem, exit 2, nothing on stdout, out.json as it was.
    bad = [
        (["--trials", "0"], "--trials must be"),
        (["--mics", "1"], "--mics must be 2, 3 or 4"),
        (["--rate", "4000"], "--rate must be"),
        (["--spacing-m", "1.5"], "--spacing-m 1.5: the estimator cannot use this array"),
        (["--seconds", "0.1"], "--seconds must be"),
        (["--snr-min", "nan"], "--snr-min"),
        (["--distance-min", "20", "--distance-max", "10"], "--distance-min"),
        (["--generator-share", "1"], "--generator-share"),
        (["--trials", "many"], "--trials"),
        (["--source", os.path.join(a.workdir, "nope.wav")], "nope.wav"),
        (["--source", wav8k], "8000 Hz, --rate is 16000 Hz"),
        (["--json", os.path.join(a.workdir, "no-such-dir", "x.json")], "no-such-dir"),
    ]
    for args, reason in bad:
        r = bearing(*(args + ["--json", out] if "--json" not in args else args))
        if r.returncode != 2 or r.stdout or r.stderr.count("\n") != 1 or not r.stderr.startswith("earshot-sim bearing: ") \
                or reason not in r.stderr:
            fail("bearing %s: exit %d, stdout %r, stderr %r" % (" ".join(args), r.returncode, r.stdout, r.stderr))
        if open(out).read() != "old" or sorted(os.listdir(a.workdir)) != sorted(["clicks-8k.wav", "clicks-16k.wav",
                                                                                  "out.json"]):
            fail("bearing %s: an output file was written: %s" % (" ".join(args), os.listdir(a.workdir)))

    # A good run: the report, and the JSON's summary equal to one recomputed from its trials.
    r = bearing("--trials", "6", "--seconds", "0.5", "--seed", "3", "--json", out)
    if r.returncode != 0:
        fail("bearing: exit %d: %s" % (r.returncode, r.stderr))
    if "earshot-sim bearing: 6 trials, 4 mics (square, 0.100 m), 16000 Hz" not in r.stdout or \
            "confidence > 0.5" not in r.stdout or "6 trials in" not in r.stderr:
        fail("bearing report: %r / %r" % (r.stdout, r.stderr))
    doc = json.load(open(out))
    trials = doc["trials"]
    if doc["settings"]["trials"] != 6 or len(trials) != 6 or [t["trial"] for t in trials] != list(range(6)):
        fail("bearing JSON trials: %r" % doc["settings"])
    s = doc["summary"]
    median, p90, worst = stats([t["error_deg"] for t in trials])
    if (s["error"]["median_deg"], s["error"]["p90_deg"], s["error"]["max_deg"]) != (median, p90, worst):
        fail("summary %r != recomputed %r" % (s["error"], (median, p90, worst)))
    confident = [t for t in trials if t["confidence"] > 0.5]
    if s["confident_fraction"] != len(confident) / 6 or s["confident_error"]["count"] != len(confident):
        fail("confident fraction %r" % s)
    for t in trials:
        d = abs(math.remainder(t["bearing_rad"] - t["true_bearing_rad"], 2 * math.pi)) * 180 / math.pi
        if t["valid"] and abs(d - t["error_deg"]) > 1e-6:
            fail("trial %d: error_deg %r, recomputed %r" % (t["trial"], t["error_deg"], d))
        if not 0.0 <= t["snr_db"] <= 10.0 + 1e-9:
            fail("trial %d: snr %r" % (t["trial"], t["snr_db"]))
    if "mirror_nearer" in s:
        fail("a square is not ambiguous")

    # A recording as the source, a pair of microphones: the ambiguity in the report and the JSON.
    r = bearing("--trials", "4", "--seconds", "0.5", "--mics", "2", "--source", wav16k, "--json", out)
    if r.returncode != 0:
        fail("bearing --source: exit %d: %s" % (r.returncode, r.stderr))
    doc = json.load(open(out))
    if doc["settings"]["source"] != wav16k or "mirror_nearer" not in doc["summary"] or \
            "ambiguous array (front/back)" not in r.stdout:
        fail("bearing --source --mics 2: %r" % doc["summary"])
    for t in doc["trials"]:
        if not t["ambiguous"] or t["nearer_error_deg"] > t["error_deg"]:
            fail("pair trial %r" % t)
    leftovers = [f for f in os.listdir(a.workdir) if ".tmp" in f]
    if leftovers:
        fail("temporary files left: %r" % leftovers)
    print("bearing CLI: ok")


if __name__ == "__main__":
    main()
