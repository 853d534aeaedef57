#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Scores the jackhammer detectors on generated scenes (docs/audio.md, docs/audio-results.md).

  tools/audio/evaluate.py --sim build/host-release/bin/earshot-sim --workdir build/audio-eval \
      [--sets dev,heldout] [--detectors paper,robust,robust-v1,energy] [--write docs/audio-results.md]
      [--check] [--regenerate] [--keep-csv] [--jobs 2]

For every set it generates the corpus (tools/audio/make_corpus.py, skipped when the manifest is
already there unless --regenerate), runs `earshot-sim detect` with each detector over every
scene, and scores each hop's state against the labels:
  correct   fraction of hops whose state equals the label (ON inside a burst, OFF outside)
  latency   per burst: end time of the first ON hop at or after the burst start, minus the start
            (a burst with no ON hop before its end is 'missed')
  release   per detected burst: end time of the first OFF hop at or after the burst end, minus
            the end (still ON at the next burst or the end of the file: 'latched')
  false ON  seconds ON outside every burst
Hard negatives are also totalled per class (the synthetic source, or the real clip), and the
targets hold per class. The detector judged is `robust`; `robust-v1` (the robust
detector's reduced configuration) is its 'before' in a before/after table when both are evaluated. --check exits 1 unless
`robust` meets every target on every evaluated set. --keep-csv keeps the per-hop CSVs (all cues) in
WORKDIR/<set>-csv/. Timings go to standard error, never into the written report.
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time
import wave
from concurrent.futures import ThreadPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DETECTORS = "paper,robust,robust-v1,energy"
JUDGED = "robust"  # the detector the targets apply to
BEFORE = "robust-v1"  # the robust detector's reduced configuration, shown beside it
TARGETS = {"correct_snr_ge0": 0.93, "correct_snr_m3": 0.85, "correct_real": 0.90, "latency_s": 0.300,
           "release_s": 0.600, "false_on_class_frac": 0.01}
JH_KINDS = ("jh", "realjh", "realjh_speech")
REAL_KINDS = ("realjh", "realjh_speech")


def fail(msg, code=2):
    print("evaluate: " + msg, file=sys.stderr)
    sys.exit(code)


def run_detect(sim, wav, det, csv_path):
    r = subprocess.run([sim, "detect", wav, "--detector", det, "--csv", csv_path], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed on %s: %s" % (det, wav, r.stderr.strip()))
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1, usecols=(0, 1), ndmin=2)
    return data[:, 0], data[:, 1].astype(int)


def preflight(sim, detectors, workdir):
    """Every detector asked for must be one the simulator knows: one line naming it if not."""
    os.makedirs(workdir, exist_ok=True)
    d = tempfile.mkdtemp(prefix=".preflight-", dir=workdir)
    try:
        wav = os.path.join(d, "noise.wav")
        pcm = (np.random.default_rng(0).standard_normal(1600) * 300).astype("<i2")
        with wave.open(wav, "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(16000)
            w.writeframes(pcm.tobytes())
        for det in detectors:
            r = subprocess.run([sim, "detect", wav, "--detector", det, "--csv", os.path.join(d, "out.csv")],
                               capture_output=True, text=True)
            if r.returncode != 0:
                lines = [ln for ln in r.stderr.strip().splitlines() if ln.strip()]
                fail("%s refuses detector '%s': %s" % (sim, det, lines[-1] if lines else "exit %d" % r.returncode))
    finally:
        shutil.rmtree(d, ignore_errors=True)


def read_labels(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["start_s"]), float(r["end_s"])) for r in rows]


def score(t, z, labels):
    hop = t[1] - t[0] if len(t) > 1 else 0.004
    truth = np.zeros(len(t), dtype=int)
    for a, b in labels:
        truth[(t > a) & (t <= b)] = 1
    res = {"correct": float(np.mean(z == truth)), "false_on_s": float(np.sum((z == 1) & (truth == 0)) * hop),
           "duration_s": float(len(t) * hop), "neg_s": float(np.sum(truth == 0) * hop), "latency": [],
           "release": [], "missed": 0, "latched": 0}
    for k, (a, b) in enumerate(labels):
        inside = np.nonzero((t >= a) & (t <= b) & (z == 1))[0]
        if len(inside) == 0:
            res["missed"] += 1
            continue  # a missed burst has no release time
        res["latency"].append(float(t[inside[0]] - a))
        nxt = labels[k + 1][0] if k + 1 < len(labels) else t[-1] + hop
        after = np.nonzero((t >= b) & (t < nxt) & (z == 0))[0]
        if len(after) == 0:
            res["latched"] += 1
        else:
            res["release"].append(float(t[after[0]] - b))
    return res


def med(v):
    return float(np.median(v)) if len(v) else float("nan")


def evaluate_set(sim, corpus, detectors, jobs, csv_dir=None):
    with open(os.path.join(corpus, "manifest.csv")) as f:
        scenes = list(csv.DictReader(f))
    for s in scenes:
        s.setdefault("class", "")
        if not s["class"] and s["kind"] == "neg":
            s["class"] = s["scene"][4:].rsplit("_", 1)[0]
        elif not s["class"] and s["kind"] == "realneg":
            s["class"] = s["scene"]
    out = {}
    with tempfile.TemporaryDirectory(dir=os.path.dirname(os.path.abspath(corpus))) as tmp, \
            ThreadPoolExecutor(max_workers=jobs) as pool:
        where = csv_dir or tmp
        if csv_dir:
            os.makedirs(csv_dir, exist_ok=True)
        futures = {}
        for s in scenes:
            wav = os.path.join(corpus, s["scene"] + ".wav")
            for d in detectors:
                futures[(s["scene"], d)] = pool.submit(run_detect, sim, wav, d,
                                                       os.path.join(where, "%s.%s.csv" % (s["scene"], d)))
        for s in scenes:
            labels = read_labels(os.path.join(corpus, s["scene"] + ".labels.csv"))
            for d in detectors:
                try:
                    t, z = futures[(s["scene"], d)].result()
                except RuntimeError as e:
                    fail(str(e), 1)
                out[(s["scene"], d)] = score(t, z, labels)
    return scenes, out


def group_of(s):
    if s["kind"] in ("jh", "realjh"):
        return "jh_m3" if float(s["snr_db"]) < 0 else "jh_ge0"
    if s["kind"] == "realjh_speech":
        return "real_speech"
    return "neg"


def neg_classes(scenes):
    """Hard-negative classes in order of first appearance."""
    out = []
    for s in scenes:
        if group_of(s) == "neg" and s["class"] not in out:
            out.append(s["class"])
    return out


def totals(scenes, res, det, pred):
    sel = [s for s in scenes if pred(s)]
    if not sel:
        return None
    rs = [res[(s["scene"], det)] for s in sel]
    dur = sum(r["duration_s"] for r in rs)
    return {
        "n": len(sel),
        "correct": sum(r["correct"] * r["duration_s"] for r in rs) / dur,
        "min_correct": min(r["correct"] for r in rs),
        "latency": med(sum((r["latency"] for r in rs), [])),
        "release": med(sum((r["release"] for r in rs), [])),
        "bursts": sum(len(r["latency"]) + r["missed"] for r in rs),
        "missed": sum(r["missed"] for r in rs),
        "latched": sum(r["latched"] for r in rs),
        "false_on_s": sum(r["false_on_s"] for r in rs),
        "neg_s": sum(r["neg_s"] for r in rs),
        "false_on_frac": sum(r["false_on_s"] for r in rs) / max(1e-9, sum(r["neg_s"] for r in rs)),
    }


def fmt_ms(x):
    return "-" if x != x else "%.0f" % (1000 * x)


def check_targets(scenes, res, det):
    """List of (key, target, measured, ok) for one detector."""
    ge0 = totals(scenes, res, det, lambda s: group_of(s) == "jh_ge0")
    m3 = totals(scenes, res, det, lambda s: group_of(s) == "jh_m3")
    real = totals(scenes, res, det, lambda s: s["kind"] in REAL_KINDS)
    jh = totals(scenes, res, det, lambda s: s["kind"] in JH_KINDS)
    out = []
    if ge0:
        out.append(("ge0", "correct on jackhammer scenes, SNR >= 0 dB: >= %.2f" % TARGETS["correct_snr_ge0"],
                    "%.3f" % ge0["correct"], ge0["correct"] >= TARGETS["correct_snr_ge0"]))
    if m3:
        out.append(("m3", "correct on jackhammer scenes, SNR -3 dB: >= %.2f" % TARGETS["correct_snr_m3"],
                    "%.3f" % m3["correct"], m3["correct"] >= TARGETS["correct_snr_m3"]))
    if real:
        out.append(("real", "correct on real recordings (%d scenes): >= %.2f" % (real["n"], TARGETS["correct_real"]),
                    "%.3f" % real["correct"], real["correct"] >= TARGETS["correct_real"]))
    if jh:
        out.append(("latency", "median detection latency <= %.0f ms" % (1000 * TARGETS["latency_s"]),
                    fmt_ms(jh["latency"]) + " ms", jh["latency"] <= TARGETS["latency_s"]))
        out.append(("release", "median release <= %.0f ms" % (1000 * TARGETS["release_s"]),
                    fmt_ms(jh["release"]) + " ms", jh["release"] <= TARGETS["release_s"]))
        out.append(("latched", "no burst left latched", "%d latched of %d" % (jh["latched"], jh["bursts"]),
                    jh["latched"] == 0))
    lim = TARGETS["false_on_class_frac"]
    for cls in neg_classes(scenes):
        t = totals(scenes, res, det, lambda s, c=cls: group_of(s) == "neg" and s["class"] == c)
        out.append(("neg:" + cls, "false ON <= %.0f %%: %s (%d scene%s)" % (100 * lim, cls, t["n"], "s" * (t["n"] > 1)),
                    "%.2f %%" % (100 * t["false_on_frac"]), t["false_on_frac"] <= lim))
    return out


def report(set_name, scenes, res, detectors):
    L = []
    L.append("### Set `%s` (%d scenes)\n" % (set_name, len(scenes)))
    L.append("Totals (correct: duration-weighted fraction of time; latency/release: medians over bursts, ms):\n")
    L.append("| group | detector | scenes | correct | min correct | latency | release | missed | latched "
             "| false ON s | false ON % |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    groups = [("jackhammer, SNR >= 0 dB", True, lambda s: group_of(s) == "jh_ge0"),
              ("jackhammer, SNR -3 dB", True, lambda s: group_of(s) == "jh_m3"),
              ("real recordings (real jackhammer, with and without real speech)", True,
               lambda s: s["kind"] in REAL_KINDS),
              ("real jackhammer under real speech", True, lambda s: s["kind"] == "realjh_speech"),
              ("hard negatives (all)", False, lambda s: group_of(s) == "neg"),
              ("real negatives", False, lambda s: s["kind"] == "realneg")]
    for gname, jh, pred in groups:
        for d in detectors:
            t = totals(scenes, res, d, pred)
            if t is None:
                continue
            L.append("| %s | %s | %d | %.3f | %.3f | %s | %s | %s | %s | %.2f | %.2f |" % (
                gname, d, t["n"], t["correct"], t["min_correct"], fmt_ms(t["latency"]) if jh else "-",
                fmt_ms(t["release"]) if jh else "-", "%d/%d" % (t["missed"], t["bursts"]) if jh else "-",
                str(t["latched"]) if jh else "-", t["false_on_s"], 100 * t["false_on_frac"]))

    lim = TARGETS["false_on_class_frac"]
    L.append("\nHard negatives per class (false ON seconds / percent of the class's time; **bold** above %.0f %%):\n"
             % (100 * lim))
    L.append("| class | scenes | seconds | " + " | ".join(detectors) + " |")
    L.append("|---|---|---|" + "---|" * len(detectors))
    for cls in neg_classes(scenes):
        cells = []
        t0 = None
        for d in detectors:
            t = totals(scenes, res, d, lambda s, c=cls: group_of(s) == "neg" and s["class"] == c)
            t0 = t
            cell = "%.2f / %.2f %%" % (t["false_on_s"], 100 * t["false_on_frac"])
            cells.append("**%s**" % cell if t["false_on_frac"] > lim else cell)
        L.append("| %s | %d | %.0f | %s |" % (cls, t0["n"], t0["neg_s"], " | ".join(cells)))

    if JUDGED in detectors:
        L.append("\n`%s` against the targets:\n" % JUDGED)
        L.append("| target | measured | met |")
        L.append("|---|---|---|")
        for _key, name, val, ok in check_targets(scenes, res, JUDGED):
            L.append("| %s | %s | %s |" % (name, val, "yes" if ok else "**NO**"))
    if JUDGED in detectors and BEFORE in detectors:
        before = {k: (v, ok) for k, _n, v, ok in check_targets(scenes, res, BEFORE)}
        L.append("\nBefore / after: `%s` (before) and `%s` (after) on every target:\n" % (BEFORE, JUDGED))
        L.append("| target | %s | met | %s | met |" % (BEFORE, JUDGED))
        L.append("|---|---|---|---|---|")
        for key, name, val, ok in check_targets(scenes, res, JUDGED):
            bv, bok = before.get(key, ("-", True))
            L.append("| %s | %s | %s | %s | %s |" % (name, bv, "yes" if bok else "**NO**", val, "yes" if ok else "**NO**"))

    L.append("\nPer scene (correct / median latency ms / median release ms / false ON s; `L` = bursts latched, "
             "`M` = bursts missed):\n")
    L.append("| scene | SNR dB | description | " + " | ".join(detectors) + " |")
    L.append("|---|---|---|" + "---|" * len(detectors))
    for s in scenes:
        cells = []
        for d in detectors:
            r = res[(s["scene"], d)]
            extra = ""
            if r["latched"]:
                extra += " L%d" % r["latched"]
            if r["missed"]:
                extra += " M%d" % r["missed"]
            cells.append("%.2f / %s / %s / %.1f%s" % (r["correct"], fmt_ms(med(r["latency"])), fmt_ms(med(r["release"])),
                                                     r["false_on_s"], extra))
        L.append("| %s | %s | %s | %s |" % (s["scene"], s["snr_db"] or "-", s["description"], " | ".join(cells)))
    L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", required=True, help="path to earshot-sim")
    ap.add_argument("--workdir", required=True, help="where corpora are generated (never committed)")
    ap.add_argument("--sets", default="dev,heldout")
    ap.add_argument("--detectors", default=DEFAULT_DETECTORS,
                    help="comma list of earshot-sim detectors (default %s)" % DEFAULT_DETECTORS)
    ap.add_argument("--write", help="write the markdown report here (temp file + rename)")
    ap.add_argument("--check", action="store_true", help="exit 1 unless the robust detector meets the targets")
    ap.add_argument("--known-miss", action="append", default=[], metavar="TARGET",
                    help="a target --check reports but does not fail on (a class as neg:CLASS, or ge0, m3, "
                         "real, latency, release, latched); repeatable")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--regenerate", action="store_true", help="generate the corpora even if present")
    ap.add_argument("--keep-csv", action="store_true", help="keep the per-hop CSVs in WORKDIR/<set>-csv/")
    a = ap.parse_args()
    if not os.access(a.sim, os.X_OK) or os.path.isdir(a.sim):
        fail("%s: not an executable earshot-sim" % a.sim)
    detectors = [d.strip() for d in a.detectors.split(",") if d.strip()]
    if not detectors or len(set(detectors)) != len(detectors):
        fail("--detectors: give a comma list of distinct detector names, got '%s'" % a.detectors)
    keys = {"ge0", "m3", "real", "latency", "release", "latched"}
    for k in a.known_miss:
        if k not in keys and not k.startswith("neg:"):
            fail("--known-miss: '%s' is not a target (neg:CLASS, %s)" % (k, ", ".join(sorted(keys))))
    if a.check and JUDGED not in detectors:
        fail("--check judges '%s': add it to --detectors" % JUDGED)
    sets = [s.strip() for s in a.sets.split(",") if s.strip()]
    preflight(a.sim, detectors, a.workdir)
    sections = []
    seen_keys = set()
    all_ok = True
    summary_lines = []
    t_all = time.monotonic()
    # Corpora first, up to --jobs sets at a time (one process each; every scene has its own seed).
    todo = [s for s in sets if a.regenerate or not os.path.isfile(os.path.join(a.workdir, s, "manifest.csv"))]
    running = []
    while todo or running:
        while todo and len(running) < max(1, a.jobs):
            s = todo.pop(0)
            running.append((s, subprocess.Popen([sys.executable, os.path.join(HERE, "make_corpus.py"),
                                                 os.path.join(a.workdir, s), "--set", s], stdout=subprocess.DEVNULL)))
        s, proc = running.pop(0)
        if proc.wait() != 0:
            for _s, other in running:
                other.kill()
            fail("make_corpus.py failed for set '%s' (exit %d)" % (s, proc.returncode), 1)
    print("evaluate: corpora ready in %.1f s" % (time.monotonic() - t_all), file=sys.stderr)
    for set_name in sets:
        corpus = os.path.join(a.workdir, set_name)
        t1 = time.monotonic()
        csv_dir = os.path.join(a.workdir, set_name + "-csv") if a.keep_csv else None
        scenes, res = evaluate_set(a.sim, corpus, detectors, a.jobs, csv_dir)
        t2 = time.monotonic()
        print("evaluate: set %s: %d scenes, detection and scoring %.1f s" % (set_name, len(scenes), t2 - t1),
              file=sys.stderr)
        sections.append(report(set_name, scenes, res, detectors))
        if JUDGED in detectors:
            for key, name, val, ok in check_targets(scenes, res, JUDGED):
                seen_keys.add(key)
                known = key in a.known_miss
                all_ok &= ok or known
                verdict = "ok" if ok else ("FAILED (known miss)" if known else "FAILED")
                summary_lines.append("%-8s %-72s %-18s %s" % (set_name, name, val, verdict))
    print("evaluate: %s in %.1f s" % (",".join(sets), time.monotonic() - t_all), file=sys.stderr)
    if summary_lines:
        print("\n".join(summary_lines))
    if a.write:
        head = open(os.path.join(HERE, "results_header.md")).read()
        text = head + "\n" + "\n".join(sections)
        tmp = a.write + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.write)
    unknown = [k for k in a.known_miss if JUDGED in detectors and k not in seen_keys]
    if unknown:
        fail("--known-miss: no such target in the evaluated sets: %s" % ", ".join(unknown))
    if a.check and not all_ok:
        print("evaluate: the %s detector missed a target (see above)" % JUDGED, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
