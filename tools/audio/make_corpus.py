#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Deterministic, seeded generator of jackhammer scenes and hard negatives (docs/audio.md).

  tools/audio/make_corpus.py OUTDIR [--set dev|heldout|small] [--seconds 30] [--only TEXT]

Writes OUTDIR/<scene>.wav (16 kHz mono int16 unless a scene says otherwise), OUTDIR/<scene>.labels.csv
(header start_s,end_s then one row per jackhammer burst; header only for negatives) and
OUTDIR/manifest.csv (scene,kind,class,snr_db,description). The same set name always gives the same
bytes (numpy PCG64 seeded per scene index, espeak-ng and sox are deterministic, the real clips are
read from installed Debian packages). Sets differ only in their seeds: 'dev' is what the detector
is tuned on, 'heldout' is never tuned on, 'small' is a short subset for the ctest regression run.

Kinds: jh (synthetic jackhammer), realjh (the real opensfx jackhammer clip, looped), realjh_speech
(the real jackhammer in long bursts with real speech over the whole scene), neg (synthetic hard
negative; class = its source), realneg (real recordings without a jackhammer; class =
realneg_<clip>). Real audio: tools/audio/opensfx.py (openttd-opensfx), tools/audio/speech_clips.py
(asterisk-core-sounds-{en,fr,it}-wav); nothing audio is committed.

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
import speech_clips  # noqa: E402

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


# ---------------------------------------------------------------- building blocks of the new classes
def fft_convolve(x, h):
    """Linear convolution through the FFT, cut to len(x)."""
    m = len(x) + len(h) - 1
    nfft = 1 << int(np.ceil(np.log2(max(2, m))))
    return np.fft.irfft(np.fft.rfft(x, nfft) * np.fft.rfft(h, nfft), nfft)[:len(x)]


def place(x, i, s):
    """x[i:i+len(s)] += s, clipped to x."""
    if i >= len(x) or i + len(s) <= 0:
        return
    a = max(0, -i)
    m = min(len(s), len(x) - i)
    x[i + a:i + m] += s[a:m]


def modes(rng, k, f_range, tau_range, length_s, rate=RATE):
    """Sum of k exponentially decaying sinusoids (ringing of a struck object)."""
    t = np.arange(int(length_s * rate)) / rate
    y = np.zeros(len(t))
    for _ in range(k):
        f = rng.uniform(*f_range)
        if f < rate / 2:
            y += rng.uniform(0.2, 1.0) * np.sin(2 * np.pi * f * t + rng.uniform(0, 6.28)) * np.exp(-t / rng.uniform(*tau_range))
    return y


def click(rng, tau_range, length_s, rate=RATE):
    t = np.arange(int(length_s * rate)) / rate
    return rng.standard_normal(len(t)) * np.exp(-t / rng.uniform(*tau_range))


def rate_track(rng, n, f0, drift=(0.005, 0.04), walk=0.002, rate=RATE):
    """A firing rate over time: f0 with a slow sinusoidal wander (drift, relative, period 3-15 s) and a
    slow random walk (walk per 0.1 s step, relative)."""
    t = np.arange(n) / rate
    d = rng.uniform(*drift) * np.sin(2 * np.pi * t / rng.uniform(3, 15) + rng.uniform(0, 6.28))
    steps = int(n / rate * 10) + 2
    w = np.interp(t, np.arange(steps) / 10.0, np.cumsum(rng.standard_normal(steps)) * walk)
    return f0 * (1.0 + d + w - w[0])


def firing_pulses(rng, n, phase, tau_ms, lo, hi, jitter=0.1, half=0.0, templates=8, rate=RATE):
    """One short decaying noise pulse per cycle of phase (engine firing / exhaust / valve events).
    Pulse amplitude jitter (relative), half = alternate-cycle amplitude difference (4-stroke cyclic
    variation: the pattern repeats at half the firing rate). Pulses come from a few random templates."""
    k = np.floor(phase / (2 * np.pi)).astype(np.int64)
    idx = np.nonzero(np.diff(k) > 0)[0] + 1
    if len(idx) == 0:
        return np.zeros(n)
    amp = np.maximum(0.0, 1.0 + jitter * rng.standard_normal(len(idx)))
    if half:
        amp *= 1.0 + half * np.where(k[idx] % 2 == 0, 1.0, -1.0)
    tau = rng.uniform(*tau_ms) / 1000.0
    length = int(6 * tau * rate) + 8
    tt = np.arange(length) / rate
    group = rng.integers(templates, size=len(idx))
    imp = np.zeros((templates, n))
    imp[group, idx] = amp
    out = np.zeros(n)
    for g in range(templates):
        tmpl = rng.standard_normal(length) * np.exp(-tt / (tau * rng.uniform(0.8, 1.25)))
        out += fft_convolve(imp[g], tmpl)
    return fft_filter(out, lo=rng.uniform(*lo), hi=rng.uniform(*hi))


def harmonics(rng, phase, f0, f_max=4000.0, max_h=24):
    """Harmonic series of the firing rate, random phases, 1/h^a roll-off."""
    a = rng.uniform(0.6, 1.2)
    y = np.zeros(len(phase))
    for h in range(1, max_h + 1):
        if h * f0 > f_max:
            break
        y += np.sin(h * phase + rng.uniform(0, 6.28)) / h ** a
    return y


def room_ir(rng, rate=RATE):
    """Impulse response of a room or yard: the direct sound, discrete early reflections (regular
    flutter echo between parallel walls, or irregular spacing) 10-70 ms apart with decaying gains,
    and an exponential diffuse tail (RT60 0.3-1.5 s, air absorption as a low-pass)."""
    rt60 = rng.uniform(0.3, 1.5)
    length = int((rt60 * 1.1 + 0.1) * rate)
    h = np.zeros(length)
    h[0] = 1.0
    spacing = rng.uniform(0.010, 0.070)
    flutter = bool(rng.random() < 0.5)
    count = int(rng.integers(4, 16))
    g = rng.uniform(0.35, 0.8)
    first = rng.uniform(0.3, 0.8)
    t = spacing if flutter else rng.uniform(0.005, spacing)
    smear = np.array([0.25, 0.5, 0.25])  # each wall bounce a little low-passed
    for k in range(count):
        i = int(t * rate)
        if i + 3 >= length:
            break
        h[i:i + 3] += first * g ** k * smear / 0.5
        t += spacing * (1.0 + rng.uniform(-0.03, 0.03)) if flutter else spacing * rng.uniform(0.5, 1.5)
    tt = np.arange(length) / rate
    onset = rng.uniform(0.008, 0.04)
    tail = rng.standard_normal(length) * np.exp(-6.91 * tt / rt60) * np.clip((tt - onset) / 0.01, 0, 1)
    tail = fft_filter(tail, hi=rng.uniform(2500, 7000))
    ratio_db = rng.uniform(-8, 3)  # diffuse energy over direct energy
    h += tail * np.sqrt(10 ** (ratio_db / 10) / (np.sum(tail ** 2) + 1e-30))
    desc = "%s %.0f ms x%d, RT60 %.1f s" % ("flutter" if flutter else "reflections", 1000 * spacing, count, rt60)
    return h, desc


def looped_real(rng, clip, n, segs, xfade_s=0.015, drift_db=1.5, rate=RATE):
    """A real clip looped over each segment with natural variation: a random start phase per
    segment, crossfades at the loop points, and a slow gain drift of up to +-drift_db."""
    x = np.zeros(n)
    k = max(1, int(xfade_s * rate))
    L = len(clip)
    if L <= 2 * k:
        raise ValueError("clip too short to loop")
    win = np.ones(L)
    win[:k] = np.linspace(0, 1, k)
    win[-k:] = np.linspace(1, 0, k)
    period = L - k
    for a, b in segs:
        i, j = int(a * rate), min(n, int(b * rate))
        m = j - i
        start = int(rng.integers(period))
        copies = (start + m) // period + 2
        y = np.zeros(copies * period + k)
        for c in range(copies):
            y[c * period:c * period + L] += clip * win
        seg = y[start:start + m]
        knots = int(m / rate) + 2
        g_db = drift_db * np.interp(np.arange(m) / rate, np.arange(knots), rng.uniform(-1, 1, knots))
        x[i:j] = seg * 10 ** (g_db / 20)
    return x * mask_from_segments(segs, n, ramp_s=0.02)


def loop_trim(x, rate, below_db=20.0):
    """Cuts a clip's faded-in start and faded-out end (10 ms RMS more than below_db under the median)
    so a loop does not drop out once per period."""
    k = max(1, int(0.01 * rate))
    m = len(x) // k
    e = np.sqrt(np.mean(x[:m * k].reshape(m, k) ** 2, axis=1)) + 1e-12
    ok = np.nonzero(20 * np.log10(e / np.median(e)) > -below_db)[0]
    return x[ok[0] * k:(ok[-1] + 1) * k] if len(ok) else x


# ---------------------------------------------------------------- new hard-negative classes
def aliasing_rate(rng):
    """A firing rate whose envelope modulation, or one of its harmonics, aliases into the blow-rate
    band (10-35 Hz) at a 250 Hz envelope rate (4 ms hops of 8 ms frames, 1 ms sub-blocks)."""
    mode = int(rng.integers(4))
    if mode == 0:
        return rng.uniform(40, 50), "~45 Hz"
    if mode == 1:  # k-th harmonic at 250 - (15..35) Hz
        k = int(rng.choice([1, 2, 3, 4], p=[0.2, 0.35, 0.25, 0.2]))
        return (250 - rng.uniform(15, 35)) / k, "%dx = 250-b" % k
    if mode == 2:  # second harmonic of the power envelope near 250 Hz
        return 125 + rng.choice([-1.0, 1.0]) * rng.uniform(4, 16), "~125 Hz"
    return rng.uniform(36, 130), "36-130 Hz"


def aliasing_engine(rng, n, rate=RATE):
    """Engines, generators and compressors with envelope modulation at 36-130 Hz (and near 225 Hz),
    sinusoidal (a modulated carrier) or impulsive (one short pulse per firing, high crest) or both,
    with slow rate drift and sometimes 4-stroke cyclic variation at half the firing rate. 2-3 machines
    one after the other, each 6-15 s, starting and stopping with 0.3-1.5 s ramps."""
    total = n / rate
    x = np.zeros(n)
    desc = []
    t = rng.uniform(0.0, 2.0)
    while t < total - 3.0:
        b = min(total, t + rng.uniform(6, 15))
        f0, mode = aliasing_rate(rng)
        f = rate_track(rng, n, f0)
        phase = 2 * np.pi * np.cumsum(f) / rate + rng.uniform(0, 6.28)
        style = str(rng.choice(["sinusoidal", "impulsive", "both"]))
        half = rng.uniform(0.1, 0.35) if rng.random() < 0.5 else 0.0
        parts = []
        if style in ("sinusoidal", "both"):
            carrier = set_power(harmonics(rng, phase, f0), rng.uniform(0.2, 1.0)) + set_power(
                fft_filter(rng.standard_normal(n), lo=rng.uniform(200, 800), hi=rng.uniform(3000, 7000)), 1.0)
            m = 1.0 + rng.uniform(0.4, 0.95) * np.sin(phase)
            if half:
                m += half * np.sin(phase / 2 + rng.uniform(0, 6.28))
            parts.append(set_power(carrier * m, 1.0))
        if style in ("impulsive", "both"):
            pulses = firing_pulses(rng, n, phase, tau_ms=(0.4, 2.5), lo=(300, 1500), hi=(3000, 7500),
                                   jitter=rng.uniform(0.05, 0.2), half=half)
            floor = fft_filter(rng.standard_normal(n), lo=200, hi=rng.uniform(3000, 7000))
            parts.append(set_power(pulses, 1.0) + set_power(floor, 10 ** (-rng.uniform(3, 20) / 10)))
        seg = sum(parts) * mask_from_segments([(t, b)], n, ramp_s=rng.uniform(0.3, 1.5))
        x += seg * 10 ** (rng.uniform(-3, 3) / 20)
        desc.append("%.1f Hz (%s) %s%s" % (f0, mode, style, ", 4-stroke" if half else ""))
        t = b + rng.uniform(0, 3)
    return x, "; ".join(desc)


KNOCK_DB = (-15.0, -3.0)  # crest of the high-passed 1 ms envelope then 3.5-8 dB; the real diesel clips measure 3.6-5.9 dB


def generator(rng, n, rate=RATE):
    """A diesel generator set alone: firing rate 25-60 Hz (small single- and twin-cylinder sets run at
    25-30 Hz, four-cylinder 1500/1800 rpm sets at 50/60 Hz), governed (small drift, load steps that
    dip and recover), harmonics of the firing rate, impulsive exhaust pulses (low-passed at 150-500
    Hz), fan/alternator/mechanical noise, and diesel knock: one short 1-6 kHz pulse per firing,
    KNOCK_DB relative to that noise. Sometimes starts (rate ramping up) or stops inside the scene."""
    total = n / rate
    t = np.arange(n) / rate
    f0 = rng.uniform(25, 60)
    f = rate_track(rng, n, f0, drift=(0.002, 0.01), walk=0.0005)
    for _ in range(int(rng.integers(0, 3))):
        t0 = rng.uniform(3, total - 3)
        f = f * (1.0 - rng.uniform(0.02, 0.06) * (t >= t0) * np.exp(-np.maximum(t - t0, 0) / rng.uniform(0.5, 2.0)))
    on_a, on_b = 0.0, total
    if rng.random() < 0.4:
        on_a = rng.uniform(1, 5)
        ramp = rng.uniform(1, 3)
        f = f * (0.5 + 0.5 * np.clip((t - on_a) / ramp, 0, 1))
    if rng.random() < 0.3:
        on_b = rng.uniform(total - 6, total - 1)
    phase = 2 * np.pi * np.cumsum(f) / rate
    harm = harmonics(rng, phase, f0, f_max=2500, max_h=40)
    exhaust = firing_pulses(rng, n, phase, tau_ms=(2, 6), lo=(30, 60), hi=(150, 500), jitter=rng.uniform(0.05, 0.15))
    fan_db = rng.uniform(3, 10)  # fan, alternator and mechanical noise, dB under the exhaust harmonics
    knock_db = rng.uniform(KNOCK_DB[0], KNOCK_DB[1])  # diesel knock, dB relative to that noise
    knock = firing_pulses(rng, n, phase, tau_ms=(0.3, 1.5), lo=(800, 1500), hi=(3000, 6000),
                          jitter=rng.uniform(0.2, 0.4))
    fan = fft_filter(rng.standard_normal(n), lo=rng.uniform(100, 300), hi=rng.uniform(3000, 7000))
    x = (set_power(harm, 1.0) + set_power(exhaust, rng.uniform(0.5, 2.0)) + set_power(fan, 10 ** (-fan_db / 10))
         + set_power(knock, 10 ** ((-fan_db + knock_db) / 10)))
    x *= mask_from_segments([(on_a, on_b)], n, ramp_s=0.5)
    desc = "%.1f Hz firing, knock %+.0f dB" % (f0, knock_db)
    if on_a > 0:
        desc += ", starts at %.1f s" % on_a
    if on_b < total:
        desc += ", stops at %.1f s" % on_b
    return x, desc


def alarms(rng, n, rate=RATE):
    """Site alarms one after another (3-10 s each): reversing alarms (900-3000 Hz, 0.8-2.5 Hz on/off),
    broadband (noise) reversing alarms, two-tone alarms, wailing and yelping sirens, pulsed alarms
    at 2-12 Hz on/off."""
    total = n / rate
    x = np.zeros(n)
    kinds = []
    t = rng.uniform(0.3, 2.0)
    while t < total - 1.0:
        kind = str(rng.choice(["reversing", "broadband", "two-tone", "wail", "yelp", "pulsed"]))
        b = min(total, t + rng.uniform(3, 10))
        i, j = int(t * rate), int(b * rate)
        tt = np.arange(j - i) / rate
        gate = np.ones(j - i)
        if kind in ("reversing", "broadband", "pulsed"):
            hz = rng.uniform(0.8, 2.5) if kind != "pulsed" else rng.uniform(2, 12)
            gate = (((tt * hz) + rng.uniform(0, 1)) % 1.0 < rng.uniform(0.3, 0.7)).astype(float)
            gate = np.clip(fft_filter(gate, hi=rng.uniform(50, 400)), 0, None)
        if kind == "broadband":
            sig = fft_filter(rng.standard_normal(j - i), lo=rng.uniform(300, 800), hi=rng.uniform(4000, 7500))
        else:
            if kind == "two-tone":
                f1 = rng.uniform(400, 1200)
                f2 = f1 * rng.uniform(1.2, 1.6)
                freq = np.where((tt * rng.uniform(0.5, 4)) % 1.0 < 0.5, f1, f2)
                freq = fft_filter(freq - freq.mean(), hi=100) + freq.mean()
            elif kind in ("wail", "yelp"):
                fc = rng.uniform(600, 1400)
                period = rng.uniform(2, 6) if kind == "wail" else 1.0 / rng.uniform(3, 8)
                freq = fc * (1 + rng.uniform(0.25, 0.5) * np.sin(2 * np.pi * tt / period + rng.uniform(0, 6.28)))
            elif kind == "reversing":
                freq = np.full(j - i, rng.uniform(900, 3000))
            else:
                freq = np.full(j - i, rng.uniform(1000, 4000))
            ph = 2 * np.pi * np.cumsum(freq) / rate
            sig = np.sin(ph) + rng.uniform(0, 0.4) * np.sin(3 * ph) + rng.uniform(0, 0.2) * np.sin(5 * ph)
        seg = sig * gate
        seg = seg / np.sqrt(power(seg[gate > 0.5]) if np.any(gate > 0.5) else power(seg))
        x[i:j] += seg * 10 ** (rng.uniform(-4, 2) / 20)
        kinds.append(kind)
        t = b + rng.uniform(0.5, 4)
    return x, ", ".join(kinds)


def _strike(rng, kind, rate=RATE):
    if kind == "hammer":
        return click(rng, (0.0003, 0.001), 0.6) + 0.6 * modes(rng, int(rng.integers(3, 7)), (600, 7000), (0.03, 0.4), 0.6)
    if kind == "pile":
        t = np.arange(int(0.8 * rate)) / rate
        thump = np.sin(2 * np.pi * rng.uniform(40, 120) * t) * np.exp(-t / rng.uniform(0.03, 0.08))
        return thump + 0.5 * click(rng, (0.0005, 0.002), 0.8) + 0.5 * modes(rng, 3, (300, 2000), (0.05, 0.3), 0.8)
    # rebar or pipe dropped: a free-free bar (modes ~ (2k+1)^2) hit, then bounces closer and closer
    base = rng.uniform(150, 600)
    fr = [base * ((2 * k + 1) / 3.0) ** 2 for k in range(1, 7)]
    taus = [rng.uniform(0.2, 1.0) / np.sqrt(k + 1) for k in range(6)]
    length = int(1.5 * rate)
    t = np.arange(length) / rate
    y = np.zeros(length)
    at, gap, amp = 0.0, rng.uniform(0.06, 0.25), 1.0
    r, shrink = rng.uniform(0.6, 0.85), rng.uniform(0.4, 0.7)
    while gap > 0.012 and at < 1.2:
        ring = sum(rng.uniform(0.2, 1.0) * np.sin(2 * np.pi * f * t + rng.uniform(0, 6.28)) * np.exp(-t / tau)
                   for f, tau in zip(fr, taus) if f < rate / 2)
        hit = (click(rng, (0.0003, 0.001), 1.5) + 0.7 * ring) * amp
        place(y, int(at * rate), hit[:length - int(at * rate)])
        at += gap
        gap *= r
        amp *= shrink
    return y


def hammer_strikes(rng, n, rate=RATE):
    """Isolated strikes and slow strike trains (0.5-3 Hz, 4-12 strikes): hammers on steel, pile
    tapping, dropped rebar bouncing, each ringing (modes decaying over 30 ms - 1 s)."""
    total = n / rate
    x = np.zeros(n + 2 * rate)
    kinds = []
    t = rng.uniform(0.3, 2.0)
    while t < total - 0.3:
        kind = str(rng.choice(["hammer", "pile", "rebar"]))
        if rng.random() < 0.5:
            place(x, int(t * rate), _strike(rng, kind) * 10 ** (rng.uniform(-4, 2) / 20))
            kinds.append(kind)
            t += rng.uniform(1.5, 6)
        else:
            hz = rng.uniform(0.5, 3.0)
            jit = rng.uniform(0.05, 0.15)
            for _ in range(int(rng.integers(4, 13))):
                if t >= total:
                    break
                place(x, int(t * rate), _strike(rng, kind) * 10 ** (rng.uniform(-2, 1) / 20))
                t += max(0.15, (1.0 / hz) * (1 + jit * rng.standard_normal()))
            kinds.append("%s train %.1f Hz" % (kind, hz))
            t += rng.uniform(1.0, 4.0)
    return x[:n], ", ".join(kinds)


def _slam(rng, kind, rate=RATE):
    length = int(0.6 * rate)
    t = np.arange(length) / rate
    y = fft_filter(rng.standard_normal(length), hi=rng.uniform(2000, 5000)) * np.exp(-t / rng.uniform(0.01, 0.04))
    y += rng.uniform(0.5, 1.2) * np.sin(2 * np.pi * rng.uniform(50, 150) * t) * np.exp(-t / rng.uniform(0.03, 0.1))
    y += rng.uniform(0.2, 1.0) * click(rng, (0.0005, 0.0015), 0.6)  # the latch / lid edge
    if kind == "tailgate":
        y += rng.uniform(0.3, 0.8) * modes(rng, 3, (150, 1500), (0.05, 0.25), 0.6)
    elif kind == "container lid":
        y += rng.uniform(0.5, 1.0) * modes(rng, 4, (80, 900), (0.15, 0.6), 0.6)
    if rng.random() < 0.35:  # metallic rattle after the hit (chain, latch, loose panel)
        at, amp = rng.uniform(0.02, 0.05), rng.uniform(0.3, 0.6)
        for _ in range(int(rng.integers(3, 9))):
            ping = modes(rng, 2, (1500, 5000), (0.005, 0.02), 0.05) + 0.5 * click(rng, (0.0003, 0.001), 0.05)
            place(y, int(at * rate), ping * amp)
            at += rng.uniform(0.015, 0.06)
            amp *= rng.uniform(0.5, 0.8)
    return y


def _slam_events(rng, total):
    """Event times: groups of 2-6 slams 0.3-2 s apart, and trains at 0.5-3 Hz (4-10 slams)."""
    times, what = [], []
    t = rng.uniform(0.5, 2.0)
    while t < total - 0.5:
        if rng.random() < 0.6:
            c = int(rng.integers(2, 7))
            for _ in range(c):
                times.append(t)
                t += rng.uniform(0.3, 2.0)
            what.append("group of %d" % c)
        else:
            hz = rng.uniform(0.5, 3.0)
            c = int(rng.integers(4, 11))
            for _ in range(c):
                times.append(t)
                t += (1.0 / hz) * (1 + 0.1 * rng.standard_normal())
            what.append("train %.1f Hz" % hz)
        t += rng.uniform(1.5, 5.0)
    return [x for x in times if x < total], what


def reverberant_slams(rng, n, rate=RATE):
    """Door, tailgate and container-lid slams in quick succession, each in a room or yard (two
    locations per scene): early reflections or flutter echo 10-70 ms apart plus a diffuse tail."""
    total = n / rate
    irs = [room_ir(rng) for _ in range(2)]
    dry = [np.zeros(n), np.zeros(n)]
    times, what = _slam_events(rng, total)
    for tk in times:
        w = int(rng.integers(2))
        kind = str(rng.choice(["door", "tailgate", "container lid"]))
        place(dry[w], int(tk * rate), _slam(rng, kind) * 10 ** (rng.uniform(-3, 1) / 20))
    x = fft_convolve(dry[0], irs[0][0]) + fft_convolve(dry[1], irs[1][0])
    return x, "%s; %s" % (", ".join(what), " / ".join(d for _, d in irs))


def real_impacts_reverb(rng, n, clips, rate=RATE):
    """Real impact recordings (metal hits, a dropped gun, a crash, a falling tree) in groups and
    trains like the slams, each through a synthetic room or yard response."""
    total = n / rate
    irs = [room_ir(rng) for _ in range(2)]
    dry = [np.zeros(n), np.zeros(n)]
    times, what = _slam_events(rng, total)
    names = ["dumpster", "gundrop", "crash", "tree"]
    for tk in times:
        c = clips[names[int(rng.integers(len(names)))]]
        c = c[:int(rng.uniform(0.4, 1.0) * len(c))]
        c = c * np.linspace(1, 0, len(c)) ** 0.5
        place(dry[int(rng.integers(2))], int(tk * rate), c * 10 ** (rng.uniform(-3, 1) / 20))
    x = fft_convolve(dry[0], irs[0][0]) + fft_convolve(dry[1], irs[1][0])
    return x, "%s; %s" % (", ".join(what), " / ".join(d for _, d in irs))


def real_speech(rng, n, rate=RATE):
    """Real speech (Asterisk prompts, tools/audio/speech_clips.py): 1-3 talkers taking turns,
    sentences back to back with 0.15-0.8 s pauses (sometimes 1-2.5 s), over the whole scene.
    Returns the speech, a mask of where it is active, and the talkers."""
    idx = speech_clips.prompt_index()
    names = sorted(idx)
    chosen = [names[i] for i in rng.choice(len(names), size=int(rng.integers(1, 4)), replace=False)]
    gain = {c: 10 ** (rng.uniform(-3, 3) / 20) for c in chosen}
    x = np.zeros(n)
    t = rng.uniform(0.0, 1.0)
    while t < n / rate - 0.5:
        c = chosen[int(rng.integers(len(chosen)))]
        s = speech_clips.load_prompt(idx[c][int(rng.integers(len(idx[c])))], rate) * gain[c]
        place(x, int(t * rate), s)
        t += len(s) / rate + (rng.uniform(0.15, 0.8) if rng.random() < 0.85 else rng.uniform(1.0, 2.5))
    k = int(0.01 * rate)
    m = n // k
    e = np.sqrt(np.mean(x[:m * k].reshape(m, k) ** 2, axis=1)) + 1e-12
    active = np.repeat(20 * np.log10(e / e.max()) > -35, k)
    active = np.concatenate([active, np.zeros(n - len(active), dtype=bool)])
    return x, active, "+".join(c.split("_")[-1] for c in chosen)


# ---------------------------------------------------------------- scenes
OLD_NEGS = ["speech", "beeps", "reversing_alarm", "hand_hammering", "door_slams", "noise_bursts",
            "modulated_engine", "grinder", "digital_silence"]
# new hard-negative classes: scenes per dev/heldout set (1 each in small)
NEW_NEGS = {"aliasing_engine": 4, "reverberant_slams": 4, "hammer_strikes": 2, "alarms": 2, "generator": 2}
# real negatives (opensfx clips looped, real speech, real impacts through a room): scenes per dev/heldout set
REAL_NEGS = {"chainsaw": 1, "sawmill": 1, "truck": 1, "smithy": 1, "propeller": 1, "bus_modern": 1, "bus_old": 1,
             "mining": 1, "dumpster": 1, "gundrop": 1, "crash": 1, "tree": 1, "crossing": 1, "speech": 2,
             "impacts_reverb": 2}
SMALL_REAL_NEGS = ["chainsaw", "sawmill", "truck", "propeller", "dumpster", "speech", "impacts_reverb"]
# clips that are continuous sounds: their faded ends are cut before looping (impacts keep their decay)
LOOP_TRIM = {"jackhammer", "sawmill", "chainsaw", "truck", "smithy", "propeller", "bus_modern", "bus_old", "mining",
             "crossing"}
REAL_DESC = {"chainsaw": "chainsaw", "sawmill": "circular saw", "truck": "truck pulling away", "smithy": "smithy hammering",
             "propeller": "piston aero engine start/idle", "bus_modern": "diesel bus passing", "bus_old": "old diesel bus start",
             "mining": "lift machinery", "dumpster": "metal hits in a dumpster", "gundrop": "heavy object dropped",
             "crash": "crash", "tree": "tree falling", "crossing": "level-crossing bell"}


def scene_list(set_name):
    """(name, kind, class, params) for one set. kind: jh (synthetic), realjh, realjh_speech, neg, realneg."""
    small = set_name == "small"
    scenes = []
    for snr in [-3, 0, 3, 6, 10]:
        for r in range(1 if small else 3):
            scenes.append(("jh_snr%+d_%d" % (snr, r), "jh", "", {"snr": snr}))
    for snr in ([0, 6] if small else [-3, 0, 6, 10]):
        scenes.append(("realjh_snr%+d" % snr, "realjh", "", {"snr": snr}))
    for sjr in ([-3, 3] if small else [-6, -3, 0, 3, 6]):
        scenes.append(("realjh_speech_sjr%+d" % sjr, "realjh_speech", "", {"sjr": sjr}))
    negs = [(c, 1 if small else 2) for c in OLD_NEGS]
    if small:
        negs = [(c, 1) for c in ["speech", "modulated_engine", "digital_silence", "hand_hammering", "grinder"]]
    negs += [(c, 1 if small else k) for c, k in NEW_NEGS.items()]
    for neg, count in negs:
        for r in range(count):
            scenes.append(("neg_%s_%d" % (neg, r), "neg", neg, {"source": neg}))
    reals = [(c, 1) for c in SMALL_REAL_NEGS] if small else list(REAL_NEGS.items())
    for clip, count in reals:
        for r in range(count):
            name = "realneg_%s" % clip + ("_%d" % r if count > 1 else "")
            scenes.append((name, "realneg", "realneg_" + clip, {"clip": clip}))
    return scenes


NEG_SOURCES = {
    "speech": speech, "beeps": beeps, "reversing_alarm": reversing_alarm, "hand_hammering": hand_hammering,
    "door_slams": door_slams, "noise_bursts": noise_bursts, "modulated_engine": modulated_engine,
    "grinder": grinder, "aliasing_engine": aliasing_engine, "generator": generator, "alarms": alarms,
    "hammer_strikes": hammer_strikes, "reverberant_slams": reverberant_slams,
}
# level of the source over the background (power dB over its active part), drawn uniformly
NEG_LEVEL_DB = {"generator": (3, 12)}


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
            j = looped_real(rng, clips["jackhammer"], n, segs)
            desc += ", real jackhammer clip (opensfx, looped)"
        on = mask_from_segments(segs, n) > 0.5
        pj = float(np.mean(np.square(j[on])))
        target = 10 ** (params["snr"] / 10.0)
        x = bg + j * np.sqrt(target / pj)
        labels = [(a, b) for a, b in segs]
        snr = params["snr"]
    elif kind == "realjh_speech":
        # The real jackhammer in long bursts, real speech over the whole scene (inside and outside
        # the bursts) at a speech-to-jackhammer ratio, site background under both.
        segs = on_off_segments(rng, seconds, on_range=(4.0, 12.0), off_range=(2.0, 6.0), start_range=(1.0, 3.0))
        j = looped_real(rng, clips["jackhammer"], n, segs)
        on = mask_from_segments(segs, n) > 0.5
        j = j / np.sqrt(float(np.mean(np.square(j[on]))))  # power 1 over the bursts
        jbr = rng.uniform(3, 10)
        bg = bg * 10 ** (-jbr / 20)
        sp, active, talkers = real_speech(rng, n)
        sp = sp * np.sqrt(10 ** (params["sjr"] / 10) / float(np.mean(np.square(sp[active]))))
        x = bg + j + sp
        snr = "%.1f" % (10 * np.log10(1.0 / power(bg + sp)))
        labels = [(a, b) for a, b in segs]
        desc += " %+.1f dB under the jackhammer, real jackhammer clip (opensfx, looped), real speech (%s) at %+d dB " \
                "to the jackhammer" % (-jbr, talkers, params["sjr"])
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
            detail = ""
            if isinstance(s, tuple):
                s, detail = s
            level_db = rng.uniform(*NEG_LEVEL_DB.get(src, (0, 10)))
            active = np.abs(s) > 1e-6
            ps = float(np.mean(np.square(s[active]))) if np.any(active) else 1.0
            x = bg + s * np.sqrt(10 ** (level_db / 10) / ps)
            desc += ", %s at %+.1f dB" % (src.replace("_", " "), level_db) + (" (%s)" % detail if detail else "")
    else:  # realneg
        clip = params["clip"]
        level_db = rng.uniform(0, 10)
        if clip == "speech":
            s, active, talkers = real_speech(rng, n)
            x = bg + s * np.sqrt(10 ** (level_db / 10) / float(np.mean(np.square(s[active]))))
            desc += ", real speech (%s) at %+.1f dB" % (talkers, level_db)
        elif clip == "impacts_reverb":
            s, detail = real_impacts_reverb(rng, n, clips)
            active = np.abs(s) > 1e-6
            x = bg + s * np.sqrt(10 ** (level_db / 10) / float(np.mean(np.square(s[active]))))
            desc += ", real impacts (opensfx) through a room at %+.1f dB (%s)" % (level_db, detail)
        else:
            segs = on_off_segments(rng, seconds, start_range=(1.0, 3.0))
            s = looped_real(rng, clips[clip], n, segs)
            on = mask_from_segments(segs, n) > 0.5
            x = bg + s * np.sqrt(10 ** (level_db / 10) / float(np.mean(np.square(s[on]))))
            desc += ", real %s clip (opensfx) at %+.1f dB" % (REAL_DESC[clip], level_db)
    # Scene level: -24 dBFS RMS, peaks limited so nothing clips.
    x = x * (10 ** (-24 / 20) / np.sqrt(power(x)))
    peak = np.max(np.abs(x))
    if peak > 0.98:
        x *= 0.98 / peak
    return x, labels, desc, snr


def load_clips():
    """opensfx clips at RATE (continuous ones with their faded ends cut, for looping)."""
    clips = {}
    for role, (rate, x, _name) in opensfx.load_clips().items():
        if role in LOOP_TRIM:
            x = loop_trim(x, rate)
        clips[role] = resample(x, rate, RATE)
    return clips


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--set", default="dev", choices=sorted(SET_SEEDS))
    ap.add_argument("--seconds", type=float, default=None, help="scene length (default 30, small: 20)")
    ap.add_argument("--only", default=None, help="only scenes whose name contains this")
    a = ap.parse_args()
    seconds = a.seconds or (20.0 if a.set == "small" else 30.0)
    os.makedirs(a.outdir, exist_ok=True)
    clips = load_clips()
    rows = []
    for idx, (name, kind, cls, params) in enumerate(scene_list(a.set)):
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
        rows.append((name, kind, cls, snr, desc))
        print("%-28s %s" % (name, desc), flush=True)
    mp = os.path.join(a.outdir, "manifest.csv")
    with open(mp + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "kind", "class", "snr_db", "description"])
        w.writerows(rows)
    os.replace(mp + ".tmp", mp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
