#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A parameter study with the earshot Python module (docs/python.md): the elliptical CBF on the
paper's scenario 2 over a grid of the CBF gain c1 and the ellipse aspect, a few trials each, with
a figure of success rate, path length and closest approach.

    PYTHONPATH=build/host-release/python /usr/bin/python3 examples/python/study.py --out DIR

Writes DIR/study.png and DIR/study.csv.
"""
import argparse
import os
import pathlib
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import earshot  # noqa: E402

SCENARIO = pathlib.Path(__file__).resolve().parents[2] / "sim_host" / "scenarios" / "paper-s2.toml"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="directory for the figure and the table")
    ap.add_argument("--trials", type=int, default=20, help="trials per grid point")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    with open(SCENARIO, "rb") as f:
        base = tomllib.load(f)
    c1s = [1.0, 2.0, 3.0, 4.0, 6.0]
    aspects = [1.0, 1.4, 1.8, 2.2, 2.6]
    success = np.zeros((len(c1s), len(aspects)))
    path = np.full_like(success, np.nan)
    closest = np.zeros_like(success)
    rows = ["c1,aspect,success_rate,path_length_m,min_signed_distance_all_m"]
    for i, c1 in enumerate(c1s):
        for j, aspect in enumerate(aspects):
            scenario = dict(base)
            scenario["controller"] = dict(base["controller"], c1=c1, ellipse_aspect=aspect)
            r = earshot.sim.run(scenario, controllers="elliptical", trials=args.trials, seed=1)
            s = r.summary["controllers"]["elliptical"]
            success[i, j] = s["success_rate"]
            if s["path_length_m"]["mean"] is not None:
                path[i, j] = s["path_length_m"]["mean"]
            closest[i, j] = s["min_signed_distance_all_m"]["min"]
            rows.append("%g,%g,%.4f,%.4f,%.4f" % (c1, aspect, success[i, j], path[i, j], closest[i, j]))
    with open(os.path.join(args.out, "study.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, data, title, cmap in zip(axes, (success, path, closest),
                                     ("success rate", "mean path length [m]", "min signed distance [m]"),
                                     ("viridis", "magma_r", "coolwarm_r")):
        im = ax.imshow(data, origin="lower", cmap=cmap, aspect="auto")
        ax.set_xticks(range(len(aspects)), ["%g" % a for a in aspects])
        ax.set_yticks(range(len(c1s)), ["%g" % c for c in c1s])
        ax.set_xlabel("ellipse aspect")
        ax.set_ylabel("c1")
        ax.set_title(title)
        for (a, b), v in np.ndenumerate(data):
            ax.text(b, a, "%.3f" % v, ha="center", va="center", fontsize=7, color="w")
        fig.colorbar(im, ax=ax)
    fig.suptitle("Elliptical CBF on paper-s2, %d trials per point (seed 1)" % args.trials)
    fig.tight_layout()
    out = os.path.join(args.out, "study.png")
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
