#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Real human speech for the corpus: the Asterisk PBX voice prompts shipped by Debian.

Packages (tools/deps), read at run time from the installed files, never copied into the tree:
  asterisk-core-sounds-en-wav  en_US_f_Allison  Allison Smith, CC BY-SA 3.0
  asterisk-core-sounds-fr-wav  fr_CA_f_June     June Wallack, CC BY-SA 3.0
  asterisk-core-sounds-it-wav  it_IT_m_Carlo    Carlo Flora, CC BY 3.0
(credits and licence texts: /usr/share/doc/asterisk-core-sounds-*-wav/copyright). Each prompt is
one studio recording of a sentence or phrase, 8 kHz mono 16-bit WAV. Only the top-level prompts
of each talker are used (not digits/, letters/, phonetic/, silence/), and only those of at least
1.5 s, so what is placed is whole sentences or phrases; leading and trailing silence is trimmed.

The prompts are telephone band (8 kHz recordings, nothing above 4 kHz), while a 16 kHz microphone
hears speech up to 8 kHz (fricatives, breath). So that a detector cannot pass the speech scenes by
looking only above 4 kHz, each prompt gets a synthetic band extension: 4-7.5 kHz noise carrying the
10 ms envelope of the prompt's own 2-4 kHz band, EXTEND_DB under that band (seeded by the file
name, so every prompt is the same wherever it is used).

  tools/audio/speech_clips.py --list      (talkers found, prompt counts, total duration)
"""
import argparse
import os
import sys
import wave
import zlib

import numpy as np

ROOT = "/usr/share/asterisk/sounds"
# talker directory -> Debian package
TALKERS = {
    "en_US_f_Allison": "asterisk-core-sounds-en-wav",
    "fr_CA_f_June": "asterisk-core-sounds-fr-wav",
    "it_IT_m_Carlo": "asterisk-core-sounds-it-wav",
}
MIN_SECONDS = 1.5
EXTEND_DB = -8.0  # level of the 4-7.5 kHz extension relative to the prompt's 2-4 kHz band


def _read(path):
    with wave.open(path) as w:
        rate, ch, width, n = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
        raw = w.readframes(n)
    if width != 2:
        return rate, None
    raw = raw[:len(raw) - len(raw) % (2 * ch)]
    x = np.frombuffer(raw, dtype="<i2").astype(np.float64).reshape(-1, ch).mean(axis=1) / 32768.0
    return rate, x


def trim(x, rate, rel_db=-40.0, pad_s=0.02):
    """Cuts leading and trailing silence (10 ms RMS below rel_db of the loudest 10 ms)."""
    k = max(1, int(0.01 * rate))
    m = len(x) // k
    if m < 2:
        return x
    e = np.sqrt(np.mean(x[:m * k].reshape(m, k) ** 2, axis=1)) + 1e-12
    on = np.nonzero(20 * np.log10(e / e.max()) > rel_db)[0]
    if len(on) == 0:
        return x[:0]
    a = max(0, on[0] * k - int(pad_s * rate))
    b = min(len(x), (on[-1] + 1) * k + int(pad_s * rate))
    return x[a:b]


def upsample2(x):
    """Exact band-limited 2x upsampling in the frequency domain, over the prompt zero-padded to a
    multiple of 1024 samples (fast FFT sizes; the prompts end in near-silence, so the circular
    wrap is harmless)."""
    m = len(x)
    n = -(-max(m, 1) // 1024) * 1024
    X = np.fft.rfft(np.concatenate([x, np.zeros(n - m)]))
    X[-1] *= 0.5  # the Nyquist bin of x splits between +/- frequencies
    Y = np.zeros(n + 1, dtype=complex)
    Y[:len(X)] = X
    return np.fft.irfft(Y, 2 * n)[:2 * m] * 2.0


_INDEX = {}
_PROMPTS = {}


def prompt_index():
    """talker -> sorted list of prompt paths of at least MIN_SECONDS (from the WAV headers)."""
    if _INDEX:
        return _INDEX
    missing = []
    for talker, pkg in TALKERS.items():
        d = os.path.join(ROOT, talker)
        if not os.path.isdir(d):
            missing.append(pkg)
            continue
        paths = []
        for name in sorted(os.listdir(d)):
            p = os.path.join(d, name)
            if not name.endswith(".wav") or not os.path.isfile(p):
                continue
            with wave.open(p) as w:
                if w.getsampwidth() == 2 and w.getnframes() >= MIN_SECONDS * w.getframerate():
                    paths.append(p)
        if not paths:
            raise SystemExit("speech_clips: no usable prompts in " + d)
        _INDEX[talker] = paths
    if missing:
        _INDEX.clear()
        raise SystemExit("speech_clips: real speech not found under %s (install Debian packages: %s)"
                         % (ROOT, " ".join(missing)))
    return _INDEX


def _band(x, lo, hi, rate):
    """Zero-phase band-pass in the frequency domain (zero-padded to a fast FFT size)."""
    n = -(-max(len(x), 1) // 1024) * 1024
    X = np.fft.rfft(x, n)
    f = np.fft.rfftfreq(n, 1.0 / rate)
    g = 1.0 / np.sqrt(1.0 + (lo / np.maximum(f, 1e-3)) ** 8) / np.sqrt(1.0 + (f / hi) ** 8)
    return np.fft.irfft(X * g, n)[:len(x)]


def extend_band(y, seed, rate=16000, rel_db=EXTEND_DB):
    """Adds 4-7.5 kHz noise with the 10 ms envelope of y's 2-4 kHz band, rel_db under that band."""
    mid = _band(y, 2000.0, 3800.0, rate)
    k = max(1, int(0.01 * rate))
    env = np.sqrt(np.convolve(mid ** 2, np.ones(k) / k, mode="same"))
    noise = _band(np.random.default_rng(seed).standard_normal(len(y)), 4000.0, 7500.0, rate)
    hf = noise * env
    p_mid, p_hf = float(np.mean(mid ** 2)), float(np.mean(hf ** 2))
    if p_mid <= 0 or p_hf <= 0:
        return y
    return y + hf * np.sqrt(10 ** (rel_db / 10) * p_mid / p_hf)


def load_prompt(path, rate_out=16000):
    """One prompt, silence trimmed, at rate_out (the prompts are 8 kHz: exact 2x upsampling, then
    the band extension)."""
    key = (path, rate_out)
    if key not in _PROMPTS:
        rate, x = _read(path)
        x = trim(x, rate)
        if rate * 2 == rate_out:
            x = extend_band(upsample2(x), zlib.crc32("/".join(path.split(os.sep)[-2:]).encode()), rate_out)
        elif rate != rate_out:
            raise SystemExit("speech_clips: %s: %d Hz, expected %d Hz" % (path, rate, rate_out // 2))
        _PROMPTS[key] = x
    return _PROMPTS[key]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    if a.list:
        for talker, paths in prompt_index().items():
            secs = 0.0
            for p in paths:
                with wave.open(p) as w:
                    secs += w.getnframes() / w.getframerate()
            print("%-18s %4d prompts, %6.1f s  (%s)" % (talker, len(paths), secs, TALKERS[talker]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
