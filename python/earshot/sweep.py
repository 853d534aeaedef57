# SPDX-License-Identifier: MIT
"""The safety sweeps of ``earshot-sweep`` (docs/reliability.md), from Python.

``fields(...)`` is ``earshot-sweep`` (random walled rooms with static obstacles and a switching
risk), ``sites(...)`` is ``earshot-sweep sites`` (random sites over what users set, judged by a
grid oracle). Both run the product's C++ sweep and return the document its ``--json`` writes, as
a dict; the same options and seed give the same document as the command line.
"""
import json
import numbers

from ._earshot import sweep as _sweep

__all__ = ["fields", "sites"]


def _what(value):
    """A value for a one-line message: short reprs as they are, anything else by its type."""
    text = repr(value)
    return text if len(text) <= 40 and "\n" not in text else "a " + type(value).__name__


def _int(value, name, lo, hi):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError("%s must be an integer, got %s" % (name, _what(value)))
    if not lo <= int(value) <= hi:
        raise ValueError("%s must be in %d..%d" % (name, lo, hi))
    return int(value)


def _float(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError("%s must be a number, got %s" % (name, _what(value)))
    return float(value)


def _controllers(value):
    if isinstance(value, (list, tuple)):
        if not value or not all(isinstance(c, str) for c in value):
            raise ValueError("controllers must be a non-empty list of names")
        return ",".join(value)
    if not isinstance(value, str):
        raise ValueError("controllers must be a string or a list of names")
    return value


def _seeds(replay):
    if replay is None:
        return []
    try:
        return [_int(s, "replay", 0, 2 ** 64 - 1) for s in replay]
    except TypeError:
        raise ValueError("replay must be a list of trial seeds") from None


def fields(trials=1000, seed=1, controllers="barrier", max_obstacles=16, risk="switching", jobs=0, replay=None):
    """``earshot-sweep --trials N --seed S ...``: the totals per controller, as its --json dict."""
    text = _sweep.fields(_int(trials, "trials", 1, 100000000), _int(seed, "seed", 0, 2 ** 64 - 1),
                         _controllers(controllers), _int(max_obstacles, "max_obstacles", 1, 64),
                         str(risk) if isinstance(risk, str) else _bad("risk"), _int(jobs, "jobs", 0, 64),
                         _seeds(replay))
    return json.loads(text)


def sites(sites=1000, seed=1, controllers="barrier", risk="mixed", max_interior_walls=2, cell_m=0.05,
          clearance_m=0.05, worst=5, jobs=0, replay=None):
    """``earshot-sweep sites --sites N --seed S ...``: the report, as its --json dict."""
    text = _sweep.sites(_int(sites, "sites", 1, 100000000), _int(seed, "seed", 0, 2 ** 64 - 1),
                        _controllers(controllers), str(risk) if isinstance(risk, str) else _bad("risk"),
                        _int(max_interior_walls, "max_interior_walls", 0, 2), _float(cell_m, "cell_m"),
                        _float(clearance_m, "clearance_m"), _int(worst, "worst", 0, 1000), _int(jobs, "jobs", 0, 64),
                        _seeds(replay))
    return json.loads(text)


def _bad(name):
    raise ValueError("%s must be a string" % name)
