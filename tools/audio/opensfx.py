#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Reads Debian openttd-opensfx's opensfx.cat (73 RIFF WAVs) and extracts clips by name.

Container: a table of (uint32 offset | 0x80000000, uint32 size) entries; at each offset a
name-length byte, the name, then the RIFF WAV bytes. Usage:
  tools/audio/opensfx.py --list
  tools/audio/opensfx.py --extract OUTDIR   (writes the clips the corpus uses)
"""
import argparse
import io
import os
import struct
import sys
import wave

import numpy as np

CANDIDATES = [
    "/usr/share/games/openttd/baseset/opensfx/opensfx.cat",
    "/usr/share/games/openttd/data/opensfx.cat",
    "/usr/share/openttd/baseset/opensfx/opensfx.cat",
]

# Corpus role -> case-insensitive substring of the entry name. Every entry carries its own credit
# (tools/audio/opensfx.py --list); the collection as a whole is CC BY-SA 3.0.
CLIPS = {
    "jackhammer": '"jackhammer"',  # air hammer, "air hammer half close.wav" by Bluesy1905, CC BY 3.0
    "sawmill": '"sawmill"',  # circular saw crosscutting, by Benboncan, CC BY 3.0
    "chainsaw": "chainsaw",  # "CHAINSAW.wav" by JFBSAUVE, CC BY 3.0
    "truck": '"truck/old bus start, pull away"',  # "file0375.mp3" by saphix, CC0 (the entry without the horn)
    "smithy": "smithy",  # "in the smithy 2", by l0calh05t, CC BY 3.0
    # engines
    "propeller": '"propeller plane start"',  # piston aero engine start and idle, by Cheeseheadburger, CC BY 3.0
    "bus_modern": '"modern bus start"',  # London bus diesel approaching and leaving, by icmusic, CC BY 3.0
    "bus_old": '"old bus start"',  # old bus diesel start, "t_start1.mp3" by roscoetoon, CC BY 3.0
    "mining": '"mining machinery"',  # "L'ascenseur - Elevator" by Aldor (public domain), CC BY 3.0
    # impacts
    "dumpster": '"train/ship breakdown"',  # metal hits in a dumpster, "Dumpster_Diving.wav" by 1sticky8, CC0
    "gundrop": '"road vehicle breakdown"',  # "Dropping a large gun.wav" by Leady, CC BY 3.0
    "crash": '"crash"',  # "crash.wav" by sagetyrtle, CC BY 3.0
    "tree": '"lumber mill: crashing tree"',  # "A Tree Falling Down.wav" by ecfike, CC0
    # alarms
    "crossing": '"level crossing"',  # railway crossing bell, "RRCrossing.wav" by Mark_Ian, CC0
}


def find_cat(path=None):
    for p in ([path] if path else []) + CANDIDATES:
        if p and os.path.isfile(p):
            return p
    raise SystemExit("opensfx.cat not found (install Debian package openttd-opensfx): tried " + ", ".join(CANDIDATES))


def entries(cat_path):
    data = open(cat_path, "rb").read()
    first_off = struct.unpack_from("<I", data, 0)[0] & 0x7FFFFFFF
    count = first_off // 8
    out = []
    for i in range(count):
        off, size = struct.unpack_from("<II", data, 8 * i)
        off &= 0x7FFFFFFF
        name_len = data[off]
        name = data[off + 1:off + 1 + name_len].rstrip(b"\0").decode("latin-1")
        wav = data[off + 1 + name_len:off + size]
        out.append((name, wav))
    return out


def decode(wav_bytes):
    """Returns (rate, float64 mono samples in [-1, 1])."""
    with wave.open(io.BytesIO(wav_bytes)) as w:
        rate, ch, width, n = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
        raw = w.readframes(n)
    raw = raw[:len(raw) - len(raw) % (width * ch)]  # some entries end in a stray byte
    if width == 1:
        x = (np.frombuffer(raw, dtype=np.uint8).astype(np.float64) - 128.0) / 128.0
    elif width == 2:
        x = np.frombuffer(raw, dtype="<i2").astype(np.float64) / 32768.0
    else:
        raise ValueError("unsupported sample width %d" % width)
    x = x.reshape(-1, ch).mean(axis=1)
    return rate, x


def load_clips(cat_path=None):
    """role -> (rate, samples, entry name) for the clips in CLIPS."""
    ents = entries(find_cat(cat_path))
    found = {}
    for role, key in CLIPS.items():
        for name, wav in ents:
            if key in name.lower():
                rate, x = decode(wav)
                found[role] = (rate, x, name)
                break
        if role not in found:
            raise SystemExit("opensfx.cat has no entry matching '%s'" % key)
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cat", help="path to opensfx.cat")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--extract", metavar="OUTDIR")
    a = ap.parse_args()
    if a.list:
        for name, wav in entries(find_cat(a.cat)):
            try:
                rate, x = decode(wav)
                print("%6d Hz %6.2f s  %s" % (rate, len(x) / rate, name))
            except (EOFError, ValueError) as e:
                print("   (unreadable: %s)  %s" % (e, name))
    if a.extract:
        os.makedirs(a.extract, exist_ok=True)
        for role, (rate, x, name) in load_clips(a.cat).items():
            p = os.path.join(a.extract, role + ".wav")
            with wave.open(p, "wb") as w:
                w.setnchannels(1)
                w.setsampwidth(2)
                w.setframerate(rate)
                w.writeframes((np.clip(x, -1, 1 - 1 / 32768) * 32768).astype("<i2").tobytes())
            print("%s <- %s" % (p, name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
