#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Scores the jackhammer detectors on generated scenes (docs/audio.md, docs/audio-results.md).

  tools/audio/evaluate.py --sim build/host-release/bin/earshot-sim --workdir build/audio-eval \
      [--sets dev,heldout] [--write docs/audio-results.md] [--check]

For every set it generates the corpus (tools/audio/make_corpus.py, skipped when the manifest is
already there), runs `earshot-sim detect` with each detector over every scene, and scores each
hop's state against the labels:
  correct   fraction of hops whose state equals the label (ON inside a burst, OFF outside)
  latency   per burst: end time of the first ON hop at or after the burst start, minus the start
            (a burst with no ON hop before its end is 'missed')
  release   per detected burst: end time of the first OFF hop at or after the burst end, minus
            the end (still ON at the next burst or the end of the file: 'latched')
  false ON  seconds ON outside every burst
--check exits 1 unless the robust detector meets the targets of docs/audio.md on every evaluated set.
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DETECTORS = ["paper", "robust", "energy"]
TARGETS = {"correct_snr_ge0": 0.90, "correct_snr_m3": 0.75, "latency_s": 0.300, "release_s": 0.600,
           "false_on_frac": 0.02}


def run_detect(sim, wav, det, csv_path):
    r = subprocess.run([sim, "detect", wav, "--detector", det, "--csv", csv_path], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("evaluate: %s failed on %s: %s" % (det, wav, r.stderr.strip()))
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1, usecols=(0, 1), ndmin=2)
    return data[:, 0], data[:, 1].astype(int)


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


def evaluate_set(sim, corpus, jobs):
    with open(os.path.join(corpus, "manifest.csv")) as f:
        scenes = list(csv.DictReader(f))
    out = {}
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {}
        for s in scenes:
            wav = os.path.join(corpus, s["scene"] + ".wav")
            for d in DETECTORS:
                futures[(s["scene"], d)] = pool.submit(run_detect, sim, wav, d,
                                                       os.path.join(tmp, "%s.%s.csv" % (s["scene"], d)))
        for s in scenes:
            labels = read_labels(os.path.join(corpus, s["scene"] + ".labels.csv"))
            for d in DETECTORS:
                t, z = futures[(s["scene"], d)].result()
                out[(s["scene"], d)] = score(t, z, labels)
    return scenes, out


def group_of(s):
    if s["kind"] in ("jh", "realjh"):
        return "jh_m3" if float(s["snr_db"]) < 0 else "jh_ge0"
    return "neg"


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
        "false_on_frac": sum(r["false_on_s"] for r in rs) / max(1e-9, sum(r["neg_s"] for r in rs)),
    }


def fmt_ms(x):
    return "-" if x != x else "%.0f" % (1000 * x)


def check_targets(scenes, res):
    """List of (target, value, ok) for the robust detector."""
    ge0 = totals(scenes, res, "robust", lambda s: group_of(s) == "jh_ge0")
    m3 = totals(scenes, res, "robust", lambda s: group_of(s) == "jh_m3")
    jh = totals(scenes, res, "robust", lambda s: group_of(s) != "neg")
    neg = totals(scenes, res, "robust", lambda s: group_of(s) == "neg")
    out = []
    if ge0:
        out.append(("correct on jackhammer scenes, SNR >= 0 dB: >= 0.90", "%.3f" % ge0["correct"],
                    ge0["correct"] >= TARGETS["correct_snr_ge0"]))
    if m3:
        out.append(("correct on jackhammer scenes, SNR -3 dB: >= 0.75", "%.3f" % m3["correct"],
                    m3["correct"] >= TARGETS["correct_snr_m3"]))
    if jh:
        out.append(("median detection latency <= 300 ms", fmt_ms(jh["latency"]) + " ms",
                    jh["latency"] <= TARGETS["latency_s"]))
        out.append(("median release <= 600 ms", fmt_ms(jh["release"]) + " ms", jh["release"] <= TARGETS["release_s"]))
        out.append(("no burst left latched", "%d latched of %d" % (jh["latched"], jh["bursts"]), jh["latched"] == 0))
    if neg:
        out.append(("falsely ON <= 2 %% on hard negatives (%d scenes, real clips included)" % neg["n"],
                    "%.2f %%" % (100 * neg["false_on_frac"]), neg["false_on_frac"] <= TARGETS["false_on_frac"]))
    return out


def report(set_name, scenes, res):
    L = []
    L.append("### Set `%s` (%d scenes)\n" % (set_name, len(scenes)))
    L.append("Totals (correct: duration-weighted fraction of time; latency/release: medians over bursts, ms):\n")
    L.append("| group | detector | scenes | correct | min correct | latency | release | missed | latched "
             "| false ON s | false ON % |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    groups = [("jackhammer, SNR >= 0 dB", lambda s: group_of(s) == "jh_ge0"),
              ("jackhammer, SNR -3 dB", lambda s: group_of(s) == "jh_m3"),
              ("jackhammer, real opensfx clip only", lambda s: s["kind"] == "realjh"),
              ("hard negatives (all)", lambda s: group_of(s) == "neg"),
              ("real opensfx negatives", lambda s: s["kind"] == "realneg")]
    for gname, pred in groups:
        for d in DETECTORS:
            t = totals(scenes, res, d, pred)
            if t is None:
                continue
            jh = gname.startswith("jackhammer")
            L.append("| %s | %s | %d | %.3f | %.3f | %s | %s | %s | %s | %.2f | %.2f |" % (
                gname, d, t["n"], t["correct"], t["min_correct"], fmt_ms(t["latency"]) if jh else "-",
                fmt_ms(t["release"]) if jh else "-", "%d/%d" % (t["missed"], t["bursts"]) if jh else "-",
                str(t["latched"]) if jh else "-", t["false_on_s"], 100 * t["false_on_frac"]))
    L.append("\nRobust detector against the targets:\n")
    L.append("| target | measured | met |")
    L.append("|---|---|---|")
    for name, val, ok in check_targets(scenes, res):
        L.append("| %s | %s | %s |" % (name, val, "yes" if ok else "**NO**"))
    L.append("\nPer scene (correct / median latency ms / median release ms / false ON s; `L` = bursts latched, "
             "`M` = bursts missed):\n")
    L.append("| scene | SNR dB | description | " + " | ".join(DETECTORS) + " |")
    L.append("|---|---|---|" + "---|" * len(DETECTORS))
    for s in scenes:
        cells = []
        for d in DETECTORS:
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
    ap.add_argument("--write", help="write the markdown report here (temp file + rename)")
    ap.add_argument("--check", action="store_true", help="exit 1 unless the robust detector meets the targets")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--regenerate", action="store_true", help="generate the corpora even if present")
    a = ap.parse_args()
    if not os.access(a.sim, os.X_OK):
        print("evaluate: %s: not an executable earshot-sim" % a.sim, file=sys.stderr)
        return 2
    sections = []
    all_ok = True
    summary_lines = []
    for set_name in a.sets.split(","):
        corpus = os.path.join(a.workdir, set_name)
        if a.regenerate or not os.path.isfile(os.path.join(corpus, "manifest.csv")):
            subprocess.run([sys.executable, os.path.join(HERE, "make_corpus.py"), corpus, "--set", set_name],
                           check=True, stdout=subprocess.DEVNULL)
        scenes, res = evaluate_set(a.sim, corpus, a.jobs)
        sections.append(report(set_name, scenes, res))
        for name, val, ok in check_targets(scenes, res):
            all_ok &= ok
            summary_lines.append("%-8s %-75s %-22s %s" % (set_name, name, val, "ok" if ok else "FAILED"))
    print("\n".join(summary_lines))
    if a.write:
        head = open(os.path.join(HERE, "results_header.md")).read()
        text = head + "\n" + "\n".join(sections)
        tmp = a.write + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.write)
    if a.check and not all_ok:
        print("evaluate: the robust detector missed a target (see above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
