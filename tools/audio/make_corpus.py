#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Deterministic, seeded generator of jackhammer scenes and hard negatives (docs/audio.md).

  tools/audio/make_corpus.py OUTDIR [--set dev|heldout|small] [--seconds 30]

Writes OUTDIR/<scene>.wav (16 kHz mono int16 unless a scene says otherwise), OUTDIR/<scene>.labels.csv
(header start_s,end_s then one row per jackhammer burst; header only for negatives) and
OUTDIR/manifest.csv (scene,kind,snr_db,description). The same set name always gives the same
bytes (numpy PCG64 seeded per scene, espeak-ng and sox are deterministic). Sets differ only in
their seeds: 'dev' is what the detector was tuned on, 'heldout' is never tuned on, 'small' is a
short subset for the ctest regression run.

SNR of a scene = 10 log10(mean power of the jackhammer over its bursts / mean power of the
rest of the scene), broadband, before any filtering.
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile
import wave

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import opensfx  # noqa: E402

RATE = 16000
SET_SEEDS = {"dev": 1000, "heldout": 9000, "small": 5000}


# ---------------------------------------------------------------- helpers
def write_wav(path, x, rate=RATE):
    x = np.asarray(x, dtype=np.float64)
    pcm = np.clip(np.round(x * 32768.0), -32768, 32767).astype("<i2")
    tmp = path + ".tmp"
    with wave.open(tmp, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(pcm.tobytes())
    os.replace(tmp, path)


def read_wav(path):
    with wave.open(path) as w:
        rate, ch, width, n = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
        raw = w.readframes(n)
    assert width == 2
    x = np.frombuffer(raw, dtype="<i2").astype(np.float64).reshape(-1, ch).mean(axis=1) / 32768.0
    return rate, x


def resample(x, rate_in, rate_out):
    """Resampling through sox (deterministic, band-limited)."""
    if rate_in == rate_out:
        return x.copy()
    with tempfile.TemporaryDirectory() as d:
        a, b = os.path.join(d, "a.wav"), os.path.join(d, "b.wav")
        scale = max(1e-9, np.max(np.abs(x)) * 1.3)  # headroom for the resampler's overshoot
        write_wav(a, x / scale, rate_in)
        subprocess.run(["sox", "-D", a, "-r", str(rate_out), b], check=True)
        return read_wav(b)[1] * scale


def power(x):
    return float(np.mean(np.square(x))) + 1e-30


def set_power(x, p):
    return x * np.sqrt(p / power(x))


def fft_filter(x, lo=None, hi=None, rate=RATE, slope=None):
    """Zero-phase band limit in the frequency domain; slope = spectral tilt exponent (pink = -0.5)."""
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(len(x), 1.0 / rate)
    g = np.ones_like(f)
    if lo is not None:
        g *= 1.0 / np.sqrt(1.0 + (lo / np.maximum(f, 1e-3)) ** 8)
    if hi is not None:
        g *= 1.0 / np.sqrt(1.0 + (f / hi) ** 8)
    if slope is not None:
        g *= np.maximum(f, 10.0) ** slope
    return np.fft.irfft(X * g, len(x))


def colored_noise(rng, n, slope):
    return fft_filter(rng.standard_normal(n), slope=slope, lo=20)


def on_off_segments(rng, total_s, on_range=(2.0, 8.0), off_range=(2.0, 6.0), start_range=(2.0, 4.0)):
    segs = []
    t = rng.uniform(*start_range)
    while True:
        d = rng.uniform(*on_range)
        if t + d > total_s - 1.0:
            break
        segs.append((t, t + d))
        t += d + rng.uniform(*off_range)
    return segs


def mask_from_segments(segs, n, rate=RATE, ramp_s=0.01):
    m = np.zeros(n)
    r = max(1, int(ramp_s * rate))
    for a, b in segs:
        i, j = int(a * rate), min(n, int(b * rate))
        m[i:j] = 1.0
        ramp = np.linspace(0, 1, r)
        m[i:i + r] *= ramp[:len(m[i:i + r])]
        m[max(i, j - r):j] *= ramp[::-1][-len(m[max(i, j - r):j]):]
    return m


# ---------------------------------------------------------------- sources
def jackhammer(rng, n, segs, rate=RATE):
    """Synthetic breaker: per blow a broadband click, metallic ringing, a thump and exhaust hiss."""
    x = np.zeros(n + rate)
    blow_hz = rng.uniform(15.0, 33.0)
    jitter = rng.uniform(0.02, 0.08)
    ring_f = rng.uniform(1500, 5000, size=3)
    ring_tau = rng.uniform(0.004, 0.015, size=3)
    pneumatic = rng.random() < 0.7
    k = int(0.06 * rate)
    t = np.arange(k) / rate
    for a, b in segs:
        tb = a + rng.uniform(0, 0.01)
        while tb < b:
            i = int(tb * rate)
            amp = 1.0 + 0.2 * rng.standard_normal()
            click = rng.standard_normal(k) * np.exp(-t / rng.uniform(0.0007, 0.0015))
            ring = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 6.28)) * np.exp(-t / tau) * rng.uniform(0.2, 0.6)
                       for f, tau in zip(ring_f, ring_tau))
            thump = 0.5 * np.sin(2 * np.pi * rng.uniform(60, 150) * t) * np.exp(-t / 0.01)
            blow = amp * (click + ring + thump)
            x[i:i + k] += blow
            if pneumatic:
                j = i + int(0.5 * rate / blow_hz)
                hiss = 0.25 * rng.standard_normal(k) * np.exp(-t / 0.008)
                x[j:j + k] += fft_filter(hiss, lo=2000, hi=7000)
            tb += (1.0 / blow_hz) * (1.0 + jitter * rng.standard_normal())
    x = fft_filter(x[:n], lo=80)
    return x * mask_from_segments(segs, n), blow_hz


def engine(rng, n, firing_hz, mod_hz=None, mod_depth=0.0, rate=RATE):
    """Harmonic engine tone at the firing rate plus filtered noise, optionally amplitude modulated."""
    t = np.arange(n) / rate
    drift = 1.0 + 0.01 * np.sin(2 * np.pi * rng.uniform(0.05, 0.2) * t)
    phase = 2 * np.pi * firing_hz * np.cumsum(drift) / rate
    x = sum(np.sin(h * phase + rng.uniform(0, 6.28)) / h for h in range(1, 12))
    x = x + 0.5 * fft_filter(rng.standard_normal(n), lo=50, hi=2500) / 0.3
    if mod_hz:
        x *= 1.0 + mod_depth * np.sin(2 * np.pi * mod_hz * t)
    return x


def site_background(rng, n, rate=RATE):
    """1-3 of: generator, compressor, excavator rumble, traffic (brown), pink noise, wind."""
    kinds = ["generator", "compressor", "excavator", "traffic", "pink"]
    chosen = rng.choice(kinds, size=rng.integers(1, 4), replace=False)
    x = np.zeros(n)
    names = []
    for kind in chosen:
        if kind == "generator":
            s = engine(rng, n, rng.choice([25.0, 30.0, 50.0]) * rng.uniform(0.98, 1.02))
        elif kind == "compressor":
            s = engine(rng, n, rng.uniform(12, 20)) + 0.5 * fft_filter(rng.standard_normal(n), lo=3000, hi=7000) * 4
        elif kind == "excavator":
            t = np.arange(n) / rate
            s = engine(rng, n, rng.uniform(25, 40)) * (1 + 0.5 * np.sin(2 * np.pi * rng.uniform(0.1, 0.4) * t))
        elif kind == "traffic":
            s = colored_noise(rng, n, -1.0)
        else:
            s = colored_noise(rng, n, -0.5)
        x += set_power(s, rng.uniform(0.3, 1.0))
        names.append(str(kind))
    return x, "+".join(names)


def speech(rng, n, rate=RATE):
    texts = [
        "Move the pallet to the north side of the slab before lunch, then check the formwork.",
        "Hey, watch out, the crane is swinging over here. Stop, stop, hold it right there!",
        "Can you hear me? I said we need two more bags of cement and the long ladder.",
        "The inspector arrives at ten. Clean up the rebar and close the east gate, please.",
        "One two three four five six seven eight nine ten, testing the radio, over.",
    ]
    voices = ["en+m3", "en+f2", "en-us+m1", "en+f4", "en-us+m7"]
    x = np.zeros(n)
    t = rng.uniform(0.5, 2.0)
    with tempfile.TemporaryDirectory() as d:
        k = 0
        while t < n / rate - 1.0:
            p = os.path.join(d, "s%d.wav" % k)
            subprocess.run(["espeak-ng", "-v", voices[rng.integers(len(voices))], "-s", str(int(rng.uniform(130, 190))),
                            "-a", "150", "-w", p, texts[rng.integers(len(texts))]], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            r, s = read_wav(p)
            s = resample(s, r, rate)
            i = int(t * rate)
            m = min(len(s), n - i)
            x[i:i + m] += s[:m] * rng.uniform(0.5, 1.0)
            t += len(s) / rate + rng.uniform(0.3, 2.5)
            k += 1
    return x


def beeps(rng, n, rate=RATE):
    t = np.arange(n) / rate
    f = rng.uniform(800, 3000)
    rate_hz = rng.uniform(1.0, 4.0)
    gate = (np.sin(2 * np.pi * rate_hz * t) > 0).astype(float)
    return np.sin(2 * np.pi * f * t) * fft_filter(gate, hi=200)


def reversing_alarm(rng, n, rate=RATE):
    t = np.arange(n) / rate
    f = rng.uniform(1000, 1200)
    gate = ((t * rng.uniform(0.9, 1.2)) % 1.0 < 0.5).astype(float)
    tone = np.sign(np.sin(2 * np.pi * f * t)) * 0.5 + np.sin(2 * np.pi * f * t)
    return tone * fft_filter(gate, hi=300)


def hand_hammering(rng, n, rate=RATE):
    x = np.zeros(n + rate)
    k = int(0.15 * rate)
    tt = np.arange(k) / rate
    f = rng.uniform(800, 3500, size=3)
    t = rng.uniform(0.2, 1.0)
    hz = rng.uniform(1.0, 3.0)
    while t < n / rate:
        i = int(t * rate)
        strike = rng.standard_normal(k) * np.exp(-tt / 0.001) + sum(
            np.sin(2 * np.pi * fi * tt) * np.exp(-tt / 0.03) for fi in f) * 0.5
        x[i:i + k] += strike * (1 + 0.2 * rng.standard_normal())
        t += (1.0 / hz) * (1 + 0.15 * rng.standard_normal())
        if rng.random() < 0.15:
            t += rng.uniform(1, 3)  # pause
    return x[:n]


def door_slams(rng, n, rate=RATE):
    x = np.zeros(n + rate)
    k = int(0.4 * rate)
    tt = np.arange(k) / rate
    t = rng.uniform(0.5, 2.0)
    while t < n / rate:
        i = int(t * rate)
        slam = fft_filter(rng.standard_normal(k), hi=3000) * np.exp(-tt / 0.05)
        slam += 0.8 * np.sin(2 * np.pi * rng.uniform(60, 120) * tt) * np.exp(-tt / 0.08)
        x[i:i + k] += slam
        if rng.random() < 0.3:  # a rattle: a second hit shortly after
            j = i + int(rng.uniform(0.05, 0.15) * rate)
            x[j:j + k] += 0.5 * slam
        t += rng.uniform(1.0, 5.0)
    return x[:n]


def noise_bursts(rng, n, rate=RATE):
    segs = on_off_segments(rng, n / rate, on_range=(0.2, 2.5), off_range=(0.5, 3.0), start_range=(0.5, 1.5))
    return rng.standard_normal(n) * mask_from_segments(segs, n, ramp_s=0.002)


def modulated_engine(rng, n, rate=RATE):
    """Engine whose envelope is modulated at a slowly sweeping rate, in and out of the 10-35 Hz band."""
    t = np.arange(n) / rate
    f_mod = rng.uniform(5, 45) + rng.uniform(5, 20) * np.sin(2 * np.pi * rng.uniform(0.02, 0.06) * t)
    f_mod = np.clip(f_mod, 3, 60)
    mod = 1.0 + rng.uniform(0.5, 0.9) * np.sin(2 * np.pi * np.cumsum(f_mod) / rate)
    return engine(rng, n, rng.uniform(20, 60)) * mod


def grinder(rng, n, rate=RATE):
    t = np.arange(n) / rate
    f = rng.uniform(3000, 6000) * (1 + 0.02 * np.sin(2 * np.pi * 0.3 * t))
    whine = np.sin(2 * np.pi * np.cumsum(f) / rate)
    hiss = fft_filter(rng.standard_normal(n), lo=2000, hi=7500)
    segs = on_off_segments(rng, n / rate, on_range=(2, 8), off_range=(1, 4), start_range=(0.5, 2))
    return (0.6 * whine + hiss / 0.25) * mask_from_segments(segs, n, ramp_s=0.2)


def looped_clip(clip, n, segs, rate=RATE):
    """The clip repeated over each segment (from a random phase), with short crossfades."""
    x = np.zeros(n)
    for a, b in segs:
        i, j = int(a * rate), min(n, int(b * rate))
        reps = int(np.ceil((j - i) / len(clip))) + 1
        x[i:j] = np.tile(clip, reps)[:j - i]
    return x * mask_from_segments(segs, n, ramp_s=0.02)


# ---------------------------------------------------------------- scenes
def scene_list(set_name):
    """(name, kind, params) for one set. kind: jh (synthetic), realjh, neg, realneg."""
    scenes = []
    snrs = [-3, 0, 3, 6, 10]
    reps = 1 if set_name == "small" else 3
    for snr in snrs:
        for r in range(reps):
            scenes.append(("jh_snr%+d_%d" % (snr, r), "jh", {"snr": snr}))
    for snr in ([0, 6] if set_name == "small" else [-3, 0, 6, 10]):
        scenes.append(("realjh_snr%+d" % snr, "realjh", {"snr": snr}))
    negs = ["speech", "beeps", "reversing_alarm", "hand_hammering", "door_slams", "noise_bursts",
            "modulated_engine", "grinder", "digital_silence"]
    if set_name == "small":
        negs = ["speech", "modulated_engine", "digital_silence", "hand_hammering", "grinder"]
    for neg in negs:
        for r in range(1 if set_name == "small" else 2):
            scenes.append(("neg_%s_%d" % (neg, r), "neg", {"source": neg}))
    for clip in (["chainsaw", "sawmill", "truck"] if set_name == "small" else ["chainsaw", "sawmill", "truck", "smithy"]):
        scenes.append(("realneg_%s" % clip, "realneg", {"clip": clip}))
    return scenes


NEG_SOURCES = {
    "speech": speech, "beeps": beeps, "reversing_alarm": reversing_alarm, "hand_hammering": hand_hammering,
    "door_slams": door_slams, "noise_bursts": noise_bursts, "modulated_engine": modulated_engine,
    "grinder": grinder,
}


def make_scene(rng, kind, params, seconds, clips):
    n = int(seconds * RATE)
    bg, bg_name = site_background(rng, n)
    bg = set_power(bg, 1.0)
    labels = []
    desc = "background " + bg_name
    snr = ""
    if kind in ("jh", "realjh"):
        segs = on_off_segments(rng, seconds)
        if kind == "jh":
            j, blow = jackhammer(rng, n, segs)
            desc += ", synthetic jackhammer %.1f blows/s" % blow
        else:
            j = looped_clip(clips["jackhammer"], n, segs)
            desc += ", real jackhammer clip (opensfx, looped)"
        on = mask_from_segments(segs, n) > 0.5
        pj = float(np.mean(np.square(j[on])))
        target = 10 ** (params["snr"] / 10.0)
        x = bg + j * np.sqrt(target / pj)
        labels = [(a, b) for a, b in segs]
        snr = params["snr"]
    elif kind == "neg":
        src = params["source"]
        if src == "digital_silence":
            # Site noise with stretches of exact zeros (a muted or disconnected microphone).
            segs = on_off_segments(rng, seconds, on_range=(2, 6), off_range=(2, 5), start_range=(0, 0.5))
            x = bg.copy()
            x[mask_from_segments(segs, n, ramp_s=0.0) > 0] = 0.0
            x[:int(1.5 * RATE)] = 0.0  # the stream also starts silent
            desc += ", digital silence stretches"
        else:
            s = NEG_SOURCES[src](rng, n)
            level_db = rng.uniform(0, 10)
            active = np.abs(s) > 1e-6
            ps = float(np.mean(np.square(s[active]))) if np.any(active) else 1.0
            x = bg + s * np.sqrt(10 ** (level_db / 10) / ps)
            desc += ", %s at %+.1f dB" % (src.replace("_", " "), level_db)
    else:  # realneg
        clip = params["clip"]
        segs = on_off_segments(rng, seconds, start_range=(1.0, 3.0))
        s = looped_clip(clips[clip], n, segs)
        level_db = rng.uniform(0, 10)
        on = mask_from_segments(segs, n) > 0.5
        x = bg + s * np.sqrt(10 ** (level_db / 10) / float(np.mean(np.square(s[on]))))
        desc += ", real %s clip (opensfx) at %+.1f dB" % (clip, level_db)
    # Scene level: -24 dBFS RMS, peaks limited so nothing clips.
    x = x * (10 ** (-24 / 20) / np.sqrt(power(x)))
    peak = np.max(np.abs(x))
    if peak > 0.98:
        x *= 0.98 / peak
    return x, labels, desc, snr


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--set", default="dev", choices=sorted(SET_SEEDS))
    ap.add_argument("--seconds", type=float, default=None, help="scene length (default 30, small: 20)")
    ap.add_argument("--only", default=None, help="only scenes whose name contains this")
    a = ap.parse_args()
    seconds = a.seconds or (20.0 if a.set == "small" else 30.0)
    os.makedirs(a.outdir, exist_ok=True)
    clips = {}
    for role, (rate, x, _name) in opensfx.load_clips().items():
        clips[role] = resample(x, rate, RATE)
    rows = []
    for idx, (name, kind, params) in enumerate(scene_list(a.set)):
        if a.only and a.only not in name:
            continue
        rng = np.random.default_rng(SET_SEEDS[a.set] + idx)
        x, labels, desc, snr = make_scene(rng, kind, params, seconds, clips)
        write_wav(os.path.join(a.outdir, name + ".wav"), x)
        lp = os.path.join(a.outdir, name + ".labels.csv")
        with open(lp + ".tmp", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["start_s", "end_s"])
            for s, e in labels:
                w.writerow(["%.4f" % s, "%.4f" % e])
        os.replace(lp + ".tmp", lp)
        rows.append((name, kind, snr, desc))
        print("%-28s %s" % (name, desc), flush=True)
    mp = os.path.join(a.outdir, "manifest.csv")
    with open(mp + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "kind", "snr_db", "description"])
        w.writerows(rows)
    os.replace(mp + ".tmp", mp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
