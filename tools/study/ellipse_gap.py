#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Why the paper's ellipse advantage does not reproduce as printed: the critical-offset model, its
check against the simulator, the binomial odds of the paper's counts, and the QP-weight study.

    ellipse_gap.py --sim EARSHOT_SIM --work DIR --json OUT.json --figures DIR [--trials N] [--jobs J]

Runs `earshot-sim run` on variants of sim_host/scenarios/paper-s1.toml and paper-s2.toml (written
into --work, which it empties first), writes every figure the study makes into --figures and the
numbers into --json (read by tools/plots/results_md.py). The functions are imported by
tests/sim/test_critical_offset.py.

The model (docs/results.md, "Why the ellipse gap does not reproduce as printed"): with one row
active the QP moves u by lambda W^-1 Lg h2, so it steers against braking at the ratio
(w_a / w_omega) v tan(psi), psi the angle between the heading and the barrier's inward normal.
Braking from v0 to rest turns psi far enough to slide past only if sin(psi0) >= exp(-(w_a / w_omega)
v0^2 / 2). A straight approach at lateral offset y meets the barrier at a psi0 fixed by y and the
shape, which gives a critical offset y*; per-axis perturbations U(-f r, f r) then pass an obstacle
with probability 1 - y* / (f r).
"""
import argparse
import copy
import json
import math
import os
import shutil
import subprocess
import sys
import tomllib

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCENARIOS = os.path.join(ROOT, "sim_host", "scenarios")
# The QP weight on omega (w_a = 1) that reproduces the paper's rates; the printed reading is 1.
CALIBRATED_W_OMEGA = 0.3
STUDY_W_OMEGA = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0)
STUDY_ASPECTS = (1.8, 3.0, 4.0)
# The paper's success counts out of 15 (its tables 2 and 3).
PAPER_COUNTS = {"paper-s1": {"circular": 7, "elliptical": 11}, "paper-s2": {"circular": 5, "elliptical": 12}}
PAPER_TRIALS = 15


# ---- scenario files -------------------------------------------------------------------------

def load_scenario(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dump_scenario(d):
    """TOML text for a scenario dict as tomllib reads it (scalars, arrays, tables, arrays of tables)."""
    out = [f"{k} = {_value(v)}" for k, v in d.items() if not isinstance(v, (dict, list)) or
           (isinstance(v, list) and not (v and isinstance(v[0], dict)))]
    for k, v in d.items():
        if isinstance(v, dict):
            out.append(f"\n[{k}]")
            out += [f"{kk} = {_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                out.append(f"\n[[{k}]]")
                out += [f"{kk} = {_value(vv)}" for kk, vv in item.items()]
    return "\n".join(out) + "\n"


def variant(d, aspect=None, w_omega=None, obstacles=None, center_factor=None):
    """A copy of scenario d with the given controller and layout changes."""
    v = copy.deepcopy(d)
    c = v.setdefault("controller", {})
    if aspect is not None:
        c["ellipse_aspect"] = float(aspect)
    if w_omega is not None:
        c["qp_weight"] = [1.0, float(w_omega)]
    if obstacles is not None:
        v["obstacles"] = obstacles
    if center_factor is not None:
        v.setdefault("perturbation", {})["center_factor"] = float(center_factor)
    return v


def single_obstacle(d, offset, index=0):
    """Scenario d with only obstacle `index`, moved by `offset` across the path (y), unperturbed."""
    o = dict(d["obstacles"][index])
    o["center"] = [o["center"][0], o["center"][1] + offset]
    return variant(d, obstacles=[o], center_factor=0.0)


# ---- the simulator --------------------------------------------------------------------------

class Sim:
    """earshot-sim run on scenario dicts; files go to workdir."""

    def __init__(self, exe, workdir, jobs=0):
        self.exe, self.workdir, self.jobs, self.count = exe, workdir, jobs, 0
        os.makedirs(workdir, exist_ok=True)

    def run(self, scenario, controllers, trials, seed=1, detector=None, name=None):
        self.count += 1
        stem = os.path.join(self.workdir, name or f"run{self.count}")
        with open(stem + ".toml", "w") as f:
            f.write(dump_scenario(scenario))
        cmd = [self.exe, "run", stem + ".toml", "--trials", str(trials), "--seed", str(seed),
               "--controller", ",".join(controllers), "--json", stem + ".json"]
        if self.jobs:
            cmd += ["--jobs", str(self.jobs)]
        if detector:
            cmd += ["--detector", detector]
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
        with open(stem + ".json") as f:
            data = json.load(f)
        if name is None:
            os.remove(stem + ".toml")
            os.remove(stem + ".json")
        return data["controllers"]

    def rates(self, scenario, controllers, trials, seed=1, detector=None, name=None):
        return {c: v["rate"] for c, v in self.summary(scenario, controllers, trials, seed, detector, name).items()}

    def summary(self, scenario, controllers, trials, seed=1, detector=None, name=None):
        """Per controller: success rate, mean path and completion time of the successful trials,
        trials that entered a physical radius."""
        got = self.run(scenario, controllers, trials, seed, detector, name)
        return {c: {"rate": got[c]["success"] / got[c]["trials"], "path_m": got[c]["path_length_m"]["mean"],
                    "time_s": got[c]["completion_time_s"]["mean"], "violations": got[c]["trials_with_violation"]}
                for c in controllers}

    def passes(self, scenario, controller):
        return self.run(scenario, [controller], 1)[controller]["per_trial"][0]["success"]


def critical_offset(sim, d, controller, iters=14):
    """Smallest lateral offset (m) of obstacle 0 at which the robot passes it, by bisection on
    single-obstacle runs over [0, f r]. Assumes passing is monotone in the offset (the test checks
    it on a grid)."""
    r = d["obstacles"][0]["radius_m"]
    lo, hi = 0.0, d.get("perturbation", {}).get("center_factor", 2.0) * r
    if sim.passes(single_obstacle(d, lo), controller):
        return 0.0
    if not sim.passes(single_obstacle(d, hi), controller):
        return hi
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if sim.passes(single_obstacle(d, mid), controller):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


# ---- the model ------------------------------------------------------------------------------

def critical_angle(w_ratio, v0):
    """psi* (rad): the least normal angle at contact from which braking from v0 turns the robot
    tangent before it stops; w_ratio = w_a / w_omega."""
    return math.asin(math.exp(-w_ratio * v0 * v0 / 2.0))


def analytic_offset(aspect, w_ratio, v0):
    """y* / r for a barrier with semi-axes A = aspect r along the path and B = r across it
    (aspect 1: the circle): tan(psi0) = aspect s / sqrt(1 - s^2) at s = y / r."""
    t = math.tan(critical_angle(w_ratio, v0))
    return t / math.sqrt(aspect * aspect + t * t)


def predicted_rate(y_star, radius, factor, obstacles):
    """Success when each obstacle's lateral shift is U(-f r, f r) and must exceed y* in size."""
    p = max(0.0, 1.0 - y_star / (factor * radius))
    return p ** obstacles


def binomial_pmf(n, p):
    return [math.comb(n, k) * p ** k * (1.0 - p) ** (n - k) for k in range(n + 1)]


def at_least(k, pmf):
    return sum(pmf[k:])


def convolve(a, b):
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def binomial_odds(rates):
    """P(at least, and at most, the paper's count in 15 trials | our rate) per scenario and
    controller, and P(at least) for the ellipse's two counts together. rates: {scenario:
    {controller: p}}."""
    out = {}
    for s, counts in PAPER_COUNTS.items():
        for c, k in counts.items():
            pmf = binomial_pmf(PAPER_TRIALS, rates[s][c])
            out[f"{s}/{c}"] = {"count": k, "rate": rates[s][c], "p_at_least": at_least(k, pmf),
                               "p_at_most": sum(pmf[:k + 1])}
    both = convolve(binomial_pmf(PAPER_TRIALS, rates["paper-s1"]["elliptical"]),
                    binomial_pmf(PAPER_TRIALS, rates["paper-s2"]["elliptical"]))
    k = PAPER_COUNTS["paper-s1"]["elliptical"] + PAPER_COUNTS["paper-s2"]["elliptical"]
    out["both/elliptical"] = {"count": k, "p_at_least": at_least(k, both)}
    return out


# ---- the study ------------------------------------------------------------------------------

def offsets_study(sim, s1, trials):
    """Critical offsets (model and measured) and success (predicted and simulated) per shape."""
    r = s1["obstacles"][0]["radius_m"]
    f = s1["perturbation"]["center_factor"]
    n = len(s1["obstacles"])
    v0 = s1["controller"]["v_des_mps"]
    rows = []
    for w in (1.0, CALIBRATED_W_OMEGA):
        shapes = [("circular", 1.0, 1.8)] + [("elliptical", a, a) for a in STUDY_ASPECTS]
        for controller, model_aspect, aspect in shapes:
            d = variant(s1, aspect=aspect, w_omega=w)
            y = critical_offset(sim, d, controller)
            ya = analytic_offset(model_aspect, 1.0 / w, v0) * r
            sim_rate = sim.rates(d, [controller], trials)[controller]
            rows.append({"controller": controller, "aspect": None if controller == "circular" else aspect,
                         "w_omega": w, "y_model_over_r": ya / r, "y_measured_over_r": y / r,
                         "rate_model": predicted_rate(ya, r, f, n), "rate_measured_offset": predicted_rate(y, r, f, n),
                         "rate_simulated": sim_rate})
    return rows


# Parameters the model leaves out (c1, c2, r) and the one it keeps (v0 = v_des).
SENSITIVITY = (("c1", 1.0), ("c1", 10.0), ("c2", 0.5), ("c2", 3.0), ("radius_m", 0.2), ("radius_m", 0.6),
               ("v_des_mps", 0.3), ("v_des_mps", 0.8))


def with_parameter(d, key, value):
    v = copy.deepcopy(d)
    if key == "radius_m":
        for o in v["obstacles"]:
            o["radius_m"] = value
    else:
        v["controller"][key] = value
    return v


def sensitivity_study(sim, s1, trials):
    """Success (derived, from measured y*, simulated) with one parameter of paper-s1 changed."""
    rows = []
    for key, value in SENSITIVITY:
        d = with_parameter(s1, key, value)
        r = d["obstacles"][0]["radius_m"]
        f = d["perturbation"]["center_factor"]
        v0 = d["controller"]["v_des_mps"]
        rates = sim.rates(d, ["circular", "elliptical"], trials)
        row = {"parameter": key, "value": value}
        for controller, aspect in (("circular", 1.0), ("elliptical", d["controller"]["ellipse_aspect"])):
            y = critical_offset(sim, d, controller)
            row[controller] = {"rate_model": predicted_rate(analytic_offset(aspect, 1.0, v0) * r, r, f, 2),
                               "rate_measured_offset": predicted_rate(y, r, f, 2),
                               "rate_simulated": rates[controller], "y_measured_over_r": y / r}
        rows.append(row)
    return rows


def weight_study(sim, s1, s2, trials, controllers):
    """Success against w_omega for every controller on both scenarios, with the model's curve on
    scenario 1 (measured critical offsets)."""
    r = s1["obstacles"][0]["radius_m"]
    f = s1["perturbation"]["center_factor"]
    out = {"w_omega": list(STUDY_W_OMEGA), "paper-s1": {}, "paper-s2": {}, "model-s1": {},
           "path_m": {"paper-s1": {}, "paper-s2": {}}, "time_s": {"paper-s1": {}, "paper-s2": {}},
           "violations": {"paper-s1": {}, "paper-s2": {}}}
    for w in STUDY_W_OMEGA:
        for name, d, det in (("paper-s1", s1, None), ("paper-s2", s2, "paper")):
            got = sim.summary(variant(d, w_omega=w), controllers, trials, detector=det)
            for c, v in got.items():
                out[name].setdefault(c, []).append(v["rate"])
                for key in ("path_m", "time_s", "violations"):
                    out[key][name].setdefault(c, []).append(v[key])
        for c in ("circular", "elliptical"):
            y = critical_offset(sim, variant(s1, w_omega=w), c)
            out["model-s1"].setdefault(c, []).append(predicted_rate(y, r, f, len(s1["obstacles"])))
    return out


def plot_weights(study, figures):
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "earshot"  # stable element ids, as tools/plots/plot_run.py
    import matplotlib.pyplot as plt

    w = study["w_omega"]
    styles = {"circular": ("tab:blue", "Circular CBF", "o"), "elliptical": ("tab:orange", "Elliptical CBF", "s"),
              "circular-plus": ("tab:blue", "Circular CBF+", "o"),
              "elliptical-plus": ("tab:orange", "Elliptical CBF+", "s")}
    paper = {s: {c: k / PAPER_TRIALS for c, k in counts.items()} for s, counts in PAPER_COUNTS.items()}
    written = []
    for stem, controllers, title in (
            ("weight_study", ("circular", "elliptical"), "The paper's controllers"),
            ("weight_study_plus", ("circular-plus", "elliptical-plus"), "Beyond the paper (-plus)")):
        plus = controllers[0].endswith("-plus")
        fig, grid = plt.subplots(2 if plus else 1, 2, figsize=(10, 7 if plus else 4), squeeze=False)
        axes = grid[0]
        for ax, s, label in zip(axes, ("paper-s1", "paper-s2"), ("Scenario 1", "Scenario 2")):
            for c in controllers:
                color, name, marker = styles[c]
                ax.plot(w, [100 * p for p in study[s][c]], marker + "-", color=color, label=f"{name}, simulated",
                        markersize=7 if marker == "o" else 4)
                base = c.replace("-plus", "")
                if s == "paper-s1" and c in study["model-s1"]:
                    ax.plot(w, [100 * p for p in study["model-s1"][c]], "--", color=color,
                            label=f"{name}, critical-offset model")
                if c in paper[s]:
                    ax.plot([1.0], [100 * paper[s][base]], "*", color=color, markersize=12, markeredgecolor="k",
                            label=f"{name}, paper (N = 15), at w = 1 and, faint, {CALIBRATED_W_OMEGA:g}")
                    ax.plot([CALIBRATED_W_OMEGA], [100 * paper[s][base]], "*", color=color, markersize=12,
                            markeredgecolor="k", alpha=0.35)
            ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
            ax.axvline(CALIBRATED_W_OMEGA, color="0.6", lw=0.8, ls=":")
            ax.set_xscale("log")
            ax.set_xticks(w)
            ax.set_xticklabels([f"{x:g}" for x in w], fontsize=7)
            ax.set_xlabel("QP weight on omega, w_omega (w_a = 1)")
            ax.set_title(label)
            ax.set_ylim(0, 105)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(f"success rate [%] (N = {study['trials']} per point)")
        axes[0].legend(fontsize=7, loc="lower left")
        if plus:
            for ax, s in zip(grid[1], ("paper-s1", "paper-s2")):
                for c in controllers:
                    color, name, marker = styles[c]
                    ax.plot(w, study["time_s"][s][c], marker + "-", color=color, label=name,
                            markersize=7 if marker == "o" else 4)
                ax.set_xscale("log")
                ax.set_xticks(w)
                ax.set_xticklabels([f"{x:g}" for x in w], fontsize=7)
                ax.set_xlabel("QP weight on omega, w_omega (w_a = 1)")
                ax.grid(alpha=0.3)
            grid[1][0].set_ylabel("mean completion time [s] (successful trials)")
            grid[1][0].legend(fontsize=7)
        fig.suptitle(title + ": success against the QP weight on steering")
        fig.tight_layout()
        for ext, metadata in (("png", {"Software": None}), ("svg", {"Date": None})):
            path = os.path.join(figures, f"{stem}.{ext}")
            fig.savefig(path, dpi=110, metadata=metadata)  # no date or version: figures diff cleanly
            written.append(path)
        plt.close(fig)
    return written


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim", required=True, help="the earshot-sim executable")
    ap.add_argument("--work", required=True, help="scratch directory (emptied first)")
    ap.add_argument("--json", required=True, help="where the numbers go")
    ap.add_argument("--figures", required=True, help="where the figures go")
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=0)
    a = ap.parse_args()
    if not os.access(a.sim, os.X_OK):
        sys.exit(f"ellipse_gap.py: {a.sim}: not an executable")
    shutil.rmtree(a.work, ignore_errors=True)
    sim = Sim(a.sim, a.work, a.jobs)
    s1 = load_scenario(os.path.join(SCENARIOS, "paper-s1.toml"))
    s2 = load_scenario(os.path.join(SCENARIOS, "paper-s2.toml"))

    offsets = offsets_study(sim, s1, a.trials)
    sensitivity = sensitivity_study(sim, s1, a.trials)
    study = weight_study(sim, s1, s2, a.trials, ["circular", "elliptical", "circular-plus", "elliptical-plus"])
    study["trials"] = a.trials
    printed = {s: {c: study[s][c][STUDY_W_OMEGA.index(1.0)] for c in ("circular", "elliptical")}
               for s in ("paper-s1", "paper-s2")}
    calibrated = {s: {c: study[s][c][STUDY_W_OMEGA.index(CALIBRATED_W_OMEGA)] for c in ("circular", "elliptical")}
                  for s in ("paper-s1", "paper-s2")}
    os.makedirs(a.figures, exist_ok=True)
    figures = plot_weights(study, a.figures)
    v0 = s1["controller"]["v_des_mps"]
    result = {
        "trials": a.trials, "seed": 1, "v0_mps": v0, "radius_m": s1["obstacles"][0]["radius_m"],
        "center_factor": s1["perturbation"]["center_factor"], "calibrated_w_omega": CALIBRATED_W_OMEGA,
        "critical_angle_deg": {str(w): math.degrees(critical_angle(1.0 / w, v0)) for w in (1.0, CALIBRATED_W_OMEGA)},
        "offsets": offsets, "sensitivity": sensitivity, "weights": study,
        "odds_printed": binomial_odds(printed), "odds_calibrated": binomial_odds(calibrated),
        "figures": [os.path.relpath(p, ROOT) for p in figures if p.endswith(".png")],
        "simulator_runs": sim.count,
    }
    tmp = a.json + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, a.json)
    for row in offsets:
        shape = "circle" if row["controller"] == "circular" else f"ellipse {row['aspect']:g}"
        print(f"w_omega {row['w_omega']:g} {shape:12s} y*/r model {row['y_model_over_r']:.3f} "
              f"measured {row['y_measured_over_r']:.3f}  success model {100 * row['rate_model']:.1f} % "
              f"from measured y* {100 * row['rate_measured_offset']:.1f} % simulated {100 * row['rate_simulated']:.1f} %")
    for row in sensitivity:
        print(f"{row['parameter']} = {row['value']:g}: " + "; ".join(
            f"{c} model {100 * row[c]['rate_model']:.1f} % measured-y* {100 * row[c]['rate_measured_offset']:.1f} % "
            f"simulated {100 * row[c]['rate_simulated']:.1f} %" for c in ("circular", "elliptical")))
    print(f"ellipse_gap.py: {sim.count} simulator runs; wrote {a.json} and {len(figures)} figure files")


if __name__ == "__main__":
    main()
