#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The paper's figures for one `earshot-sim run --out DIR --trace` directory.

  plot_run.py DIR --trial T --times 8,11,15 --out FIGDIR --prefix s1

writes FIGDIR/PREFIX_trajectories.{png,svg} (the three controllers at three time stamps, with
obstacles, inflated margins, walls and waypoints), FIGDIR/PREFIX_h1.{png,svg} (h1 of every barrier
over time, jackhammer-ON periods shaded) and, when the run used a detector,
FIGDIR/PREFIX_detector.{png,svg} (level cue, periodicity cue with thresholds, state).
Needs Debian's python3-matplotlib: run with /usr/bin/python3.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "earshot"  # stable element ids: figures diff cleanly
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Ellipse  # noqa: E402

COLOURS = {"nominal": "tab:red", "circular": "tab:blue", "elliptical": "tab:green",
           "circular-plus": "tab:purple", "elliptical-plus": "tab:orange"}
LABELS = {"nominal": "Nominal", "circular": "Circular CBF", "elliptical": "Elliptical CBF",
          "circular-plus": "Circular CBF+", "elliptical-plus": "Elliptical CBF+"}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def fnum(s):
    return float(s) if s not in ("", None) else math.nan


def on_periods(risk):
    periods, start = [], None
    for r in risk:
        t, z = fnum(r["t_s"]), fnum(r["z"])
        if z > 0.5 and start is None:
            start = t
        if z <= 0.5 and start is not None:
            periods.append((start, t))
            start = None
    if start is not None:
        periods.append((start, fnum(risk[-1]["t_s"])))
    return periods


def z_at(risk, t, dt):
    k = int(round(t / dt))
    k = max(0, min(k, len(risk) - 1))
    return fnum(risk[k]["z"])


def save(fig, outdir, name):
    fig.savefig(os.path.join(outdir, f"{name}.png"), dpi=150, bbox_inches="tight", metadata={"Software": None})
    fig.savefig(os.path.join(outdir, f"{name}.svg"), bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--trial", type=int, default=0)
    ap.add_argument("--times", default="8,11,15", help="three time stamps [s]")
    ap.add_argument("--out", required=True, help="figure directory")
    ap.add_argument("--prefix", default="run")
    ap.add_argument("--controllers", default="nominal,circular,elliptical",
                    help="comma list of controller names to draw (traces must exist)")
    a = ap.parse_args()

    try:
        with open(os.path.join(a.run_dir, "geometry.json")) as f:
            geo = json.load(f)
        risk = read_csv(os.path.join(a.run_dir, "risk.csv"))
    except (OSError, ValueError) as e:
        sys.exit(f"plot_run.py: {a.run_dir}: not a run directory ({e})")
    trial = next((t for t in geo["trials"] if t["trial"] == a.trial), None)
    if trial is None:
        sys.exit(f"plot_run.py: {a.run_dir}: trial {a.trial} was not run")
    traces = {}
    for name in a.controllers.split(","):
        path = os.path.join(a.run_dir, f"trace_{name}_t{a.trial:04d}.csv")
        if os.path.exists(path):
            traces[name] = read_csv(path)
    if not traces:
        sys.exit(f"plot_run.py: {a.run_dir}: no traces for trial {a.trial} (run with --trace)")
    os.makedirs(a.out, exist_ok=True)
    dt = geo["dt_s"]
    times = [float(x) for x in a.times.split(",")]
    width, height = geo["arena"]
    periods = on_periods(risk)

    # Trajectories at three time stamps.
    fig, axes = plt.subplots(1, len(times), figsize=(5.2 * len(times), 3.4), sharey=True)
    for ax, t in zip(axes, times):
        z = z_at(risk, t, dt)
        for w in geo["walls"]:
            ax.plot([w[0][0], w[1][0]], [w[0][1], w[1][1]], color="0.2", lw=2.5, solid_capstyle="butt")
        wx = [p[0] for p in geo["waypoints"]]
        wy = [p[1] for p in geo["waypoints"]]
        ax.plot(wx, wy, "k*", ms=8, label="waypoints")
        ax.plot([geo["start"][0]], [geo["start"][1]], "ko", ms=5)
        for o in trial["obstacles"]:
            c, r, d = o["center"], o["radius_m"], o["d_base_m"]
            ax.add_patch(Circle(c, r, color="0.55", alpha=0.8))
            if d * z > 0:
                ax.add_patch(Circle(c, r + d * z, fill=False, ls="--", color="tab:orange", lw=1.5))
        for name, rows in traces.items():
            xs = [fnum(r["x"]) for r in rows if fnum(r["t_s"]) <= t + 1e-9]
            ys = [fnum(r["y"]) for r in rows if fnum(r["t_s"]) <= t + 1e-9]
            if xs:
                ax.plot(xs, ys, color=COLOURS[name], lw=1.6, label=LABELS[name])
                ax.plot(xs[-1], ys[-1], "o", color=COLOURS[name], ms=5)
        ax.set_title(f"t = {t:g} s" + ("  (jackhammer ON: margins inflated)" if z > 0.5 else ""), fontsize=9)
        ax.set_xlim(-0.2, width + 0.2)
        ax.set_ylim(-0.2, height + 0.2)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
    axes[0].set_ylabel("y [m]")
    axes[0].legend(loc="upper left", fontsize=7, framealpha=0.9)
    fig.suptitle(f"{geo['scenario']}, trial {a.trial}: grey = physical radius, dashed = inflated margin", fontsize=10)
    save(fig, a.out, f"{a.prefix}_trajectories")

    # h1 over time, ON periods shaded.
    nb = len(trial["obstacles"])
    fig, axes = plt.subplots(nb, 1, figsize=(7, 2.2 * nb), sharex=True, squeeze=False)
    for i in range(nb):
        ax = axes[i][0]
        for s, e in periods:
            ax.axvspan(s, e, color="0.85", lw=0)
        for name, rows in traces.items():
            ts = [fnum(r["t_s"]) for r in rows]
            hs = [fnum(r[f"h1_{i}"]) for r in rows]
            ax.plot(ts, hs, color=COLOURS[name], lw=1.3, label=LABELS[name])
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(f"h1, obstacle {i + 1}")
        ax.set_yscale("symlog", linthresh=1.0)
    axes[0][0].legend(fontsize=7)
    axes[-1][0].set_xlabel("t [s]  (grey: jackhammer detected, z = 1)")
    fig.suptitle(f"{geo['scenario']}, trial {a.trial}: h1 of each controller's own barrier", fontsize=10)
    save(fig, a.out, f"{a.prefix}_h1")

    # Detector cues.
    hops_path = os.path.join(a.run_dir, "hops.csv")
    hops = read_csv(hops_path) if os.path.exists(hops_path) else []
    det = geo.get("detector")
    if hops and det:
        step = max(1, len(hops) // 6000)
        hops = hops[::step]
        t = [fnum(h["end_s"]) for h in hops]
        fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
        for ax in axes:
            for s, e in geo.get("audio_on_s", []):
                ax.axvspan(s, e, color="0.9", lw=0)
        axes[0].plot(t, [fnum(h["snr_db"]) for h in hops], lw=0.7, color="tab:blue")
        axes[1].plot(t, [fnum(h["periodicity"]) for h in hops], lw=0.7, color="tab:purple")
        if det["name"] == "paper":
            axes[0].axhline(det["snr_on_db"], color="tab:red", ls="--", lw=1, label="on")
            axes[0].axhline(det["snr_off_db"], color="tab:green", ls="--", lw=1, label="off")
            axes[1].axhline(det["periodicity_on"], color="tab:red", ls="--", lw=1)
            axes[1].axhline(det["periodicity_off"], color="tab:green", ls="--", lw=1)
            axes[0].set_ylabel("(I) SNR [dB, RMS ratio]")
        else:
            axes[0].axhline(det["snr_low_db"], color="tab:green", ls="--", lw=1, label="score 0")
            axes[0].axhline(det["snr_high_db"], color="tab:red", ls="--", lw=1, label="score 1")
            axes[1].axhline(det["periodicity_low"], color="tab:green", ls="--", lw=1)
            axes[1].axhline(det["periodicity_high"], color="tab:red", ls="--", lw=1)
            axes[0].set_ylabel("(I) level [power dB]")
        axes[0].legend(fontsize=7)
        axes[1].set_ylabel("(II) periodicity")
        axes[2].step(t, [fnum(h["state"]) for h in hops], where="post", color="k")
        axes[2].set_ylabel("(III) state z")
        axes[2].set_xlabel("t [s]  (grey: jackhammer actually sounding)")
        fig.suptitle(f"{geo['scenario']}: {det['name']} detector cues", fontsize=10)
        save(fig, a.out, f"{a.prefix}_detector")


if __name__ == "__main__":
    main()
