#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plot the control-step cost against the number of obstacles m (host ns and Cortex-M4
instructions) and fit its growth by least squares: cost = a + b m (R^2), and a + b m + c m^2 to
show the quadratic term.

Inputs: the JSON of `loop_bench --json FILE` and the console output of the fw_bench_loop firmware
(QEMU, -icount shift=0). Writes PNG and SVG (each to a temporary file, then renamed) and prints
the fits as Markdown. Run with /usr/bin/python3 (Debian's matplotlib and numpy).

usage: plot_loop_cost.py --host loop.json --target fw_bench_loop.txt --out docs/figures/loop_cost_vs_m
"""
import argparse
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LINE = re.compile(r"^(loop-step|loop-tick\(\+-40\)) m=(\d+) .*?min=(\d+) median=(\d+) p99=(\d+) max=(\d+) mean=(\d+)")


def fail(msg):
    print(f"plot_loop_cost.py: {msg}", file=sys.stderr)
    sys.exit(2)


def read_host(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        rows = sorted(data["step"], key=lambda r: r["m"])
        return data, {
            "m": np.array([r["m"] for r in rows], dtype=float),
            "median": np.array([r["ns"]["median_ns"] for r in rows]),
            "p99": np.array([r["ns"]["p99_ns"] for r in rows]),
            "p999": np.array([r["ns"]["p999_ns"] for r in rows]),
            "intrinsic_median": np.array([r["per_input_min_ns"]["median_ns"] for r in rows]),
        }
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    except (ValueError, KeyError, TypeError) as e:
        fail(f"{path}: not a loop_bench JSON file ({e})")


def read_target(path):
    series = {"loop-step": {}, "loop-tick(+-40)": {}}
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                g = LINE.match(line.strip())
                if g:
                    series[g.group(1)][int(g.group(2))] = [int(x) for x in g.groups()[2:]]
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    if not series["loop-step"]:
        fail(f"{path}: no 'loop-step m=...' lines (is this fw_bench_loop output?)")
    out = {}
    for name, rows in series.items():
        ms = sorted(rows)
        out[name] = {
            "m": np.array(ms, dtype=float),
            "median": np.array([rows[m][1] for m in ms], dtype=float),
            "max": np.array([rows[m][3] for m in ms], dtype=float),
        }
    return out


def fit(m, y):
    """Least squares a + b m with R^2, and the quadratic a2 + b2 m + c2 m^2."""
    b, a = np.polyfit(m, y, 1)
    pred = a + b * m
    ss_res = float(np.sum((y - pred) ** 2))
    ss_tot = float(np.sum((y - np.mean(y)) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    c2, b2, a2 = np.polyfit(m, y, 2)
    return {"a": a, "b": b, "r2": r2, "a2": a2, "b2": b2, "c2": c2}


def save(fig, base):
    for ext in ("png", "svg"):
        final = f"{base}.{ext}"
        tmp = f"{base}.tmp.{ext}"
        try:
            fig.savefig(tmp, dpi=130 if ext == "png" else None, format=ext)
            os.replace(tmp, final)
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            fail(f"{final}: cannot write: {e.strerror}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", required=True, help="loop_bench --json output")
    ap.add_argument("--target", required=True, help="fw_bench_loop console output")
    ap.add_argument("--out", required=True, help="output path without extension")
    args = ap.parse_args()
    meta, host = read_host(args.host)
    target = read_target(args.target)

    fits = []
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    mm = np.linspace(1, 16, 100)
    for key, label, style in (("median", "median", "o-"), ("p99", "p99", "s--"),
                              ("intrinsic_median", "median of per-input minimum", "^:")):
        ax1.plot(host["m"], host[key], style, label=label)
    f = fit(host["m"], host["median"])
    fits.append(("host median, ns", f))
    fits.append(("host per-input-minimum median, ns", fit(host["m"], host["intrinsic_median"])))
    fits.append(("host p99, ns (subnormal-dominated tail, see text)", fit(host["m"], host["p99"])))
    ax1.plot(mm, f["a"] + f["b"] * mm, "k-", lw=0.8, alpha=0.6,
             label=f"fit {f['a']:.0f} + {f['b']:.1f} m (R$^2$={f['r2']:.3f})")
    ax1.set_xlabel("obstacles m")
    ax1.set_ylabel("SafetyFilter::step latency [ns]")
    ax1.set_title(f"host x86-64 (load {meta.get('load_before', '?').split()[0]})", fontsize=10)
    ax1.set_xticks([1, 2, 4, 8, 16])
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)

    for name, label, style in (("loop-step", "SafetyFilter::step, median", "o-"),
                               ("loop-tick(+-40)", "ControlLoop::tick, median", "s--")):
        s = target[name]
        if len(s["m"]) == 0:
            continue
        ax2.plot(s["m"], s["median"], style, label=label)
        ax2.plot(s["m"], s["max"], style[0], mfc="none", alpha=0.6, label=label.replace("median", "max"))
        f = fit(s["m"], s["median"])
        fits.append((f"target {name} median, instructions", f))
        ax2.plot(mm, f["a"] + f["b"] * mm, "k-", lw=0.8, alpha=0.6)
    ft = dict(fits)["target loop-step median, instructions"]
    ax2.set_title(f"Cortex-M4 (QEMU, instructions, not cycles): fit {ft['a']:.0f} + {ft['b']:.0f} m", fontsize=10)
    ax2.set_xlabel("obstacles m")
    ax2.set_ylabel("instructions per call")
    ax2.set_xticks([1, 2, 4, 8, 16])
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    save(fig, args.out)

    print("| series | a | b per obstacle | R^2 (linear) | quadratic a + b m + c m^2 | c m^2 at m=16 / cost(16) |")
    print("|---|---|---|---|---|---|")
    for name, f in fits:
        share = f["c2"] * 256.0 / (f["a2"] + f["b2"] * 16 + f["c2"] * 256.0)
        print(f"| {name} | {f['a']:.1f} | {f['b']:.2f} | {f['r2']:.4f} | "
              f"{f['a2']:.1f} + {f['b2']:.2f} m + {f['c2']:.3f} m^2 | {100 * share:.1f}% |")


if __name__ == "__main__":
    main()
