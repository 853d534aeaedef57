#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""ctest: the critical-offset model of the paper controllers' success (tools/study/ellipse_gap.py)
against the simulator, on paper-s1 under the printed reading (qp_weight = [1, 1]).

- Passing one obstacle is a threshold in its lateral offset: on a grid of offsets, a robot that
  passes at some offset passes at every larger one (the model's premise).
- The success rate predicted from the critical offsets, (1 - y*/(f r))^2, is within 3 percentage
  points of 1000 simulated trials, for the circle and the printed ellipse.
- The one-line derivation of the circle's critical offset, sin(psi*) = exp(-(w_a/w_omega) v0^2/2),
  is within 0.03 r of the measured one, at the printed and the calibrated weight.
Scratch files go to a temporary folder under --workdir, removed at the end."""
import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "study"))
import ellipse_gap as gap  # noqa: E402

failures = []


def check(ok, msg):
    print(("ok:   " if ok else "FAIL: ") + msg)
    if not ok:
        failures.append(msg)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=a.workdir) as scratch:
        sim = gap.Sim(a.sim, scratch, jobs=2)
        s1 = gap.load_scenario(os.path.join(gap.SCENARIOS, "paper-s1.toml"))
        r = s1["obstacles"][0]["radius_m"]
        f = s1["perturbation"]["center_factor"]
        v0 = s1["controller"]["v_des_mps"]

        for controller in ("circular", "elliptical"):
            grid = [i * f * r / 16 for i in range(17)]
            passed = [sim.passes(gap.single_obstacle(s1, y), controller) for y in grid]
            first = passed.index(True) if True in passed else len(passed)
            check(0 < first < len(passed) and all(passed[first:]),
                  f"{controller}: passing is a threshold in the offset ({''.join('P' if p else '.' for p in passed)})")

        rates = sim.rates(s1, ["circular", "elliptical"], 1000, seed=1)
        for controller in ("circular", "elliptical"):
            y = gap.critical_offset(sim, s1, controller)
            predicted = gap.predicted_rate(y, r, f, len(s1["obstacles"]))
            check(abs(predicted - rates[controller]) <= 0.03,
                  f"{controller}: y* = {y / r:.3f} r predicts {100 * predicted:.1f} % success, "
                  f"simulated {100 * rates[controller]:.1f} % (1000 trials)")

        for w in (1.0, gap.CALIBRATED_W_OMEGA):
            y = gap.critical_offset(sim, gap.variant(s1, w_omega=w), "circular")
            model = gap.analytic_offset(1.0, 1.0 / w, v0)
            check(abs(model - y / r) <= 0.03,
                  f"circle, w_omega = {w:g}: derived y* = {model:.3f} r, measured {y / r:.3f} r")
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")


if __name__ == "__main__":
    main()
