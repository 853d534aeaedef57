# SPDX-License-Identifier: MIT
"""Earshot from Python: the product's C++ safety filter, QP, detectors, simulator and sweeps.

Everything numeric runs in the same C++ code the product and its command-line tools run
(the extension module ``earshot._earshot``); this package adds argument handling, results
objects and a Gymnasium-style environment (``earshot.env``). See docs/python.md.
"""
from ._earshot import __version__, MAX_OBSTACLES, MAX_WALLS, Detector, FilterParams, SafetyFilter, StepInfo
from . import qp, sim, sweep, env

__all__ = ["__version__", "SafetyFilter", "FilterParams", "StepInfo", "Detector", "qp", "sim", "sweep", "env",
           "MAX_OBSTACLES", "MAX_WALLS"]
