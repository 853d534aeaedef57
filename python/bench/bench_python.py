#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Benchmark of the Python bindings (docs/python.md, "Performance"); not a test.

  1. SafetyFilter.step from Python: the median time of one call (numpy arrays in, u and info
     out), over batches of calls on a paper-s2-like world (2 obstacles, 5 walls, relax on).
  2. earshot.sim.run against earshot-sim run: 1000 paper-s2 trials (all five controllers), the
     median wall time of each over --repeats runs, and their ratio.

    PYTHONPATH=build/host-release/python /usr/bin/python3 python/bench/bench_python.py \\
        --sim build/host-release/bin/earshot-sim

The command line's JSON goes to a temporary directory that is removed afterwards.
"""
import argparse
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import earshot

SCENARIO = pathlib.Path(__file__).resolve().parents[2] / "sim_host" / "scenarios" / "paper-s2.toml"


def bench_step(calls, batches):
    f = earshot.SafetyFilter(earshot.FilterParams(mode="elliptical", relax=True))
    obstacles = np.array([[2.5, 1.0, 0.35, 0.2], [6.5, 4.2, 0.35, 0.2]])
    walls = np.array([[0, 0, 10, 0, 0.15], [10, 0, 10, 5.5, 0.15], [10, 5.5, 0, 5.5, 0.15], [0, 5.5, 0, 0, 0.15],
                      [5, 0, 5, 3.4, 0.15]])
    target = np.array([3.8, 1.0])
    rng = np.random.default_rng(1)
    states = np.column_stack([rng.uniform(0.5, 2.0, calls), rng.uniform(0.5, 1.5, calls),
                              rng.uniform(0, 0.5, calls), rng.uniform(-0.5, 0.5, calls)])
    step = f.step
    per_call = []
    for _ in range(batches):
        t0 = time.perf_counter_ns()
        for s in states:
            step(s, target, obstacles, walls, 1.0)
        per_call.append((time.perf_counter_ns() - t0) / calls / 1000.0)
    # The loop's own cost (iterating the states), to subtract.
    t0 = time.perf_counter_ns()
    for s in states:
        pass
    loop_us = (time.perf_counter_ns() - t0) / calls / 1000.0
    return statistics.median(per_call), min(per_call), loop_us


def bench_run(sim_cli, trials, jobs, repeats, workdir):
    out = os.path.join(workdir, "cli.json")
    cli, py, cli_inner, py_inner = [], [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = subprocess.run([sim_cli, "run", str(SCENARIO), "--trials", str(trials), "--seed", "1", "--jobs",
                            str(jobs), "--json", out], capture_output=True, text=True, check=True)
        cli.append(time.perf_counter() - t0)
        cli_inner.append(float(r.stderr.split(" in ")[1].split(" s;")[0]))
        t0 = time.perf_counter()
        res = earshot.sim.run(SCENARIO, trials=trials, seed=1, jobs=jobs)
        py.append(time.perf_counter() - t0)
        py_inner.append(res.seconds)
        with open(out) as f:
            assert f.read() == res.json, "the results differ"
    return [statistics.median(x) for x in (cli, py, cli_inner, py_inner)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim", required=True, help="earshot-sim of the same build")
    ap.add_argument("--calls", type=int, default=2000, help="SafetyFilter.step calls per batch")
    ap.add_argument("--batches", type=int, default=50)
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()

    median, best, loop_us = bench_step(args.calls, args.batches)
    print("SafetyFilter.step from Python: median %.2f us per call (best batch %.2f us; %d batches of %d calls; "
          "the for loop itself %.3f us)" % (median, best, args.batches, args.calls, loop_us))
    with tempfile.TemporaryDirectory() as work:
        cli, py, cli_inner, py_inner = bench_run(args.sim, args.trials, args.jobs, args.repeats, work)
    print("paper-s2, %d trials x 5 controllers, --jobs %d, median of %d: earshot-sim run %.3f s (study %.3f s), "
          "earshot.sim.run %.3f s (study %.3f s): ratio %.3f (study %.3f)" % (
              args.trials, args.jobs, args.repeats, cli, cli_inner, py, py_inner, py / cli, py_inner / cli_inner))


if __name__ == "__main__":
    main()
