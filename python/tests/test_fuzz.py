# SPDX-License-Identifier: MIT
"""Fuzz of the binding boundary: thousands of seeded random calls of every binding with random
shapes, dtypes and values (NaN, inf, huge, negative, empty, strings, None, nested and ragged
sequences). Each call must either return a well-formed result or raise ValueError; anything else
(another exception, a crash of the interpreter) fails."""
import numpy as np
import pytest

import earshot
from earshot import qp

SPECIALS = [0.0, -0.0, 1.0, -1.0, np.nan, np.inf, -np.inf, 1e300, -1e300, 1e39, 3.4e38, 1e-45, 1e-300, 2.0 ** 63]


def random_value(rng):
    """A random argument: arrays of any dtype and shape, sequences, scalars, junk."""
    kind = rng.integers(0, 12)
    shape = tuple(int(s) for s in rng.integers(0, 6, size=int(rng.integers(0, 4))))
    if kind <= 3:
        dtype = [np.float64, np.float32, np.int16, np.int64, np.float16, np.uint8, bool, np.complex64,
                 np.dtype(">f8"), np.dtype(">f4")][int(rng.integers(0, 10))]
        a = rng.normal(scale=10.0 ** rng.integers(-3, 6), size=shape)
        if np.issubdtype(dtype, np.floating) and a.size and rng.random() < 0.4:
            a.flat[int(rng.integers(0, a.size))] = SPECIALS[int(rng.integers(0, len(SPECIALS)))]
        with np.errstate(all="ignore"):
            arr = a.astype(dtype)
        if arr.ndim >= 2 and rng.random() < 0.3:
            arr = arr.T  # non-contiguous
        return arr
    if kind == 4:
        return [float(x) for x in rng.normal(size=int(rng.integers(0, 7)))]
    if kind == 5:
        return [[float(x) for x in rng.normal(size=int(rng.integers(0, 6)))] for _ in range(int(rng.integers(0, 5)))]
    if kind == 6:
        return float(SPECIALS[int(rng.integers(0, len(SPECIALS)))])
    if kind == 7:
        return int(rng.integers(-10, 10)) * 10 ** int(rng.integers(0, 30))
    if kind == 8:
        return None
    if kind == 9:
        return ["x", 1.0, None][: int(rng.integers(0, 4))]
    if kind == 10:
        return "abcd"[: int(rng.integers(0, 5))]
    return tuple(rng.uniform(-5, 5, size=int(rng.integers(1, 6))))


def plausible(rng, n):
    """A valid-looking argument of n values (so later checks are reached too)."""
    x = rng.uniform(-5, 5, n)
    if rng.random() < 0.3:
        x[int(rng.integers(0, n))] = SPECIALS[int(rng.integers(0, len(SPECIALS)))]
    return x


def call(fn, *args, **kwargs):
    try:
        with np.errstate(over="ignore"):  # float64 audio beyond float32 is converted, by numpy
            return fn(*args, **kwargs)
    except ValueError as e:
        assert str(e) and "\n" not in str(e), repr(e)
        return None


def test_fuzz_safety_filter_step():
    rng = np.random.default_rng(20261220)
    filters = [earshot.SafetyFilter(earshot.FilterParams(mode=m, relax=bool(r)), resolve_deadlocks=bool(r))
               for m in ("nominal", "circular", "elliptical") for r in (0, 1)]
    for i in range(3000):
        f = filters[i % len(filters)]
        args = [plausible(rng, 4), plausible(rng, 2),
                np.column_stack([plausible(rng, 3), plausible(rng, 3), rng.uniform(-0.1, 1, 3), rng.uniform(-0.1, 1, 3)]),
                None, float(rng.uniform(-0.5, 1.5))]
        for k in range(5):  # replace some arguments with random junk
            if rng.random() < 0.35:
                args[k] = random_value(rng)
        out = call(f.step, *args, risk_rate=float(rng.uniform(-3, 3)) if rng.random() < 0.3 else None)
        if out is not None:
            u, info = out
            assert u.shape == (2,) and np.all(np.isfinite(u)), (i, args)
            assert info.status in ("ok", "infeasible", "invalid_input")
            assert np.all(np.abs(u) <= np.array([f.params.a_max, f.params.omega_max]) + 1e-6)


def test_fuzz_qp_solve():
    rng = np.random.default_rng(7)
    for i in range(3000):
        m = int(rng.integers(0, 35))
        args = {"target": plausible(rng, 2), "weight": np.abs(plausible(rng, 2)), "lower": -np.abs(plausible(rng, 2)),
                "upper": np.abs(plausible(rng, 2)), "normals": rng.normal(size=(m, 2)) * 10.0 ** rng.integers(-12, 20),
                "offsets": rng.normal(size=m) * 10.0 ** rng.integers(-12, 20)}
        for key in list(args):
            if rng.random() < 0.2:
                args[key] = random_value(rng)
        r = call(qp.solve, **args)
        if r is not None:
            assert r.status in ("optimal", "infeasible", "invalid_input")
            assert r.u.shape == (2,) and np.all(np.isfinite(r.u))


def test_fuzz_detectors():
    rng = np.random.default_rng(3)
    dets = [earshot.Detector(k, r) for k in ("paper", "robust", "energy") for r in (8000, 16000, 48000)]
    for i in range(1500):
        d = dets[i % len(dets)]
        if rng.random() < 0.5:
            x = random_value(rng)
        else:
            x = rng.normal(scale=10.0 ** rng.integers(-6, 3), size=int(rng.integers(0, 3000))).astype(
                [np.float32, np.float64, np.int16][int(rng.integers(0, 3))] if rng.random() < 0.9 else np.float32)
        out = call(d.process, x, nan="fault" if rng.random() < 0.5 else "raise")
        if out is not None:
            assert out.dtype == np.uint8 and set(np.unique(out)) <= {0, 1}
        if rng.random() < 0.05:
            call(d.note_missing, random_value(rng) if rng.random() < 0.5 else int(rng.integers(-5, 5000)))


def test_fuzz_constructors_and_params():
    rng = np.random.default_rng(11)
    names = ["mode", "c1", "c2", "aspect", "k1", "k2", "v_des_mps", "a_max", "omega_max", "law", "qp_weight",
             "relax", "hold_margin_m", "feasibility", "bogus"]
    for _ in range(1500):
        kwargs = {names[int(rng.integers(0, len(names)))]: random_value(rng) for _ in range(int(rng.integers(0, 4)))}
        p = call(earshot.FilterParams, **kwargs)
        if p is None:
            continue
        f = call(earshot.SafetyFilter, p, period_us=int(rng.integers(-10, 2000000)))
        if f is not None:
            out = call(f.step, plausible(rng, 4), plausible(rng, 2), [[1.0, 1.0, 0.3, 0.1]], None, 0.5)
            if out is not None:
                assert np.all(np.isfinite(out[0]))
    for _ in range(300):
        kind = ["paper", "robust", "x", "", None, 3][int(rng.integers(0, 6))]
        rate = [int(rng.integers(-1, 100000)), random_value(rng)][int(rng.integers(0, 2))]
        d = call(earshot.Detector, kind, rate)
        if d is not None:
            call(d.process, random_value(rng), nan=["raise", "fault", "x", 1][int(rng.integers(0, 4))])


def test_fuzz_sim_and_sweep_settings(scenarios):
    rng = np.random.default_rng(5)
    path = scenarios / "paper-s1.toml"
    good = {"controllers": "circular", "trials": 2, "seed": 3, "detector": "robust", "jobs": 1, "shard": "1/1",
            "trace": [0]}
    choices = {"controllers": ["all", "paper", "nope", "", "circular,,x", ["circular", 3], []],
               "trials": [0, 1, 3, -1, 10 ** 12, 2.5], "seed": [0, -1, 2 ** 64, 2 ** 64 - 1, 1.0],
               "detector": ["paper", "energy", ""], "jobs": [0, 300, -1], "shard": ["1/2", "0/1", "2/1", "a/b", (1, 2),
                                                                                 (2, 2, 2), "1/"],
               "trace": [True, False, [-1], [1, 1], "ab", 7]}
    for _ in range(300):
        kwargs = dict(good)
        for key in choices:
            if rng.random() < 0.3:
                options = choices[key] + [random_value(rng)]
                kwargs[key] = options[int(rng.integers(0, len(options)))]
        try:
            r = earshot.sim.run(path, **kwargs)
        except ValueError as e:
            assert str(e) and "\n" not in str(e)
            continue
        assert r.summary["scenario"] == "paper-s1"
    for _ in range(150):
        kwargs = {"trials": 2, "seed": 1, "jobs": 1}
        for key, options in {"controllers": ["barrier", "x", ["circular"]], "max_obstacles": [0, 1, 65, 2.0],
                             "risk": ["on", "off", "x", None], "trials": [0, 1], "replay": [[1, 2], [-1], "ab"]}.items():
            if rng.random() < 0.3:
                options = options + [random_value(rng)]
                kwargs[key] = options[int(rng.integers(0, len(options)))]
        call(earshot.sweep.fields, **kwargs)
