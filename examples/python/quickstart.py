#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Quick start of the earshot Python module (docs/python.md): one safety-filter step, a Monte
Carlo run of the paper's scenario 2, and a figure of one trial.

    PYTHONPATH=build/host-release/python /usr/bin/python3 examples/python/quickstart.py --out DIR

Writes DIR/quickstart.png (and nothing else).
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import earshot  # noqa: E402

SCENARIOS = pathlib.Path(__file__).resolve().parents[2] / "sim_host" / "scenarios"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="directory for the figure")
    ap.add_argument("--trials", type=int, default=20)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    # 1. One step of the product's safety filter: the robot at (1, 1) heading +x at 0.4 m/s,
    #    its goal at (5, 1), one obstacle (radius 0.35 m, 0.2 m more at full risk) in the way.
    f = earshot.SafetyFilter(earshot.FilterParams(mode="elliptical"))
    u, info = f.step(state=[1.0, 1.0, 0.4, 0.0], target=[5.0, 1.0], obstacles=[[2.2, 1.05, 0.35, 0.2]], walls=None,
                     z=1.0)
    print("u = [a, omega] = %s (nominal %s), status %s, h1 = %s, h2 = %s" % (u, info.u_nom, info.status, info.h1,
                                                                             info.h2))

    # 2. The paper's scenario 2, every controller, as `earshot-sim run` would run it.
    results = earshot.sim.run(SCENARIOS / "paper-s2.toml", trials=args.trials, seed=1, trace=[0])
    print(results.table)

    # 3. Trial 0: paths of every controller, and the risk with the closest barrier over time.
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": [1.6, 1]})
    scenario = earshot.sim.load_scenario(SCENARIOS / "paper-s2.toml")
    for ax_, ay_, bx_, by_ in scenario["walls"]:
        ax.plot([ax_, bx_], [ay_, by_], color="0.3", lw=2)
    traces = {c: t[0] for c, t in results.traces.items()}
    for x, y, r, d in next(iter(traces.values()))["obstacles"]:
        ax.add_patch(plt.Circle((x, y), r, color="0.6"))
        ax.add_patch(plt.Circle((x, y), r + d, fill=False, ls="--", color="0.4"))
    wp = np.array(scenario["waypoints"])
    ax.plot(wp[:, 0], wp[:, 1], "k*", ms=10, label="waypoints")
    for k, (controller, trace) in enumerate(traces.items()):
        color = "C%d" % k
        ax.plot(trace["state"][:, 0], trace["state"][:, 1], color=color, label=controller)
        if controller != "nominal":  # (the nominal controller has no barriers)
            # fmin ignores the NaN of ticks without barrier reports (braking at the goal).
            bx.plot(trace["t_s"], np.fmin.reduce(trace["h1"], axis=1), color=color, label=controller)
    ax.set_aspect("equal")
    ax.set_xlim(-0.2, scenario["arena"][0] + 0.2)
    ax.set_ylim(-0.2, scenario["arena"][1] + 0.2)
    ax.set_title("paper-s2, trial 0")
    ax.legend(fontsize=7, loc="lower right")
    t = np.arange(len(results.risk["z"])) * scenario["controller"]["dt_s"]
    bx.fill_between(t, 0, results.risk["z"] * 5, color="orange", alpha=0.3, label="risk z (x5)")
    bx.set_ylim(-0.5, 8)
    bx.set_xlabel("t [s]")
    bx.set_ylabel("closest barrier h1")
    bx.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(args.out, "quickstart.png")
    fig.savefig(path, dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
