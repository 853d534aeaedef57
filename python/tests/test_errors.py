# SPDX-License-Identifier: MIT
"""Bad arguments at the binding boundary raise ValueError with a one-line message naming the
argument (wrong shapes, dtypes, NaN and inf, values beyond float32, unknown names), before any
product code runs."""
import numpy as np
import pytest

import earshot
from earshot import qp

S = [1.0, 1.0, 0.0, 0.0]
G = [5.0, 1.0]
OBS = [[2.5, 1.0, 0.35, 0.2]]


def one_line(excinfo):
    msg = str(excinfo.value)
    assert msg and "\n" not in msg
    return msg


@pytest.mark.parametrize("args,pattern", [
    ((S[:3], G, OBS, None, 0.0), r"state must have 4 values, got 3"),
    ((np.zeros((2, 2)), G, OBS, None, 0.0), r"state must have shape \(4,\), got \(2, 2\)"),
    (([1.0, np.nan, 0, 0], G, OBS, None, 0.0), r"state\[1\] is not finite \(nan\)"),
    ((S, [np.inf, 0.0], OBS, None, 0.0), r"target\[0\] is not finite \(inf\)"),
    ((S, G, [[2.5, 1.0]], None, 0.0), r"obstacles must have shape \(n, 3 or 4\), got \(1, 2\)"),
    ((S, G, np.zeros((17, 4)), None, 0.0), r"obstacles has 17 rows, at most 16"),
    ((S, G, [[2.5, 1.0, 1e39, 0.0]], None, 0.0), r"obstacles\[0, 2\] = 1e\+39 is beyond float32's range"),
    ((S, G, OBS, np.zeros((2, 3)), 0.0), r"walls must have shape \(n, 4 or 5\)"),
    ((S, G, OBS, None, float("nan")), r"z is not finite"),
    ((S, G, OBS, None, "high"), r"z must be a number"),
    ((S, G, np.array([["a", "b", "c", "d"]]), None, 0.0), r"obstacles must be a real numeric array"),
    ((S, G, [[1, 2, 3], [1, 2]], None, 0.0), r"obstacles must be a numeric array"),
    (("abcd", G, OBS, None, 0.0), r"state"),
])
def test_filter_step_rejects(args, pattern):
    f = earshot.SafetyFilter()
    with pytest.raises(ValueError, match=pattern) as e:
        f.step(*args)
    one_line(e)
    # The filter itself was never called: no fault counted.
    assert f.faults["invalid_input"] == 0


def test_filter_construction_rejects():
    with pytest.raises(ValueError, match="mode must be nominal, circular or elliptical, got 'oval'"):
        earshot.FilterParams(mode="oval")
    with pytest.raises(ValueError, match="unknown parameter 'gain'"):
        earshot.FilterParams(gain=2.0)
    with pytest.raises(ValueError, match="c1 is not finite"):
        earshot.FilterParams(c1=float("nan"))
    with pytest.raises(ValueError, match="law must be paper or scheduled"):
        earshot.FilterParams(law="pid")
    with pytest.raises(ValueError, match="period_us must be an integer"):
        earshot.SafetyFilter(period_us=0)
    with pytest.raises(ValueError, match="params must be a FilterParams"):
        earshot.SafetyFilter(params=3)
    with pytest.raises(ValueError, match="unknown parameter"):
        earshot.SafetyFilter({"bogus": 1})
    with pytest.raises(ValueError, match="stop_at_goal must be True or False"):
        earshot.SafetyFilter().step(S, G, stop_at_goal="yes")


@pytest.mark.parametrize("kwargs,pattern", [
    ({"target": [0.0]}, r"target must have 2 values"),
    ({"target": [0.0, 0.0], "normals": [[1.0, 0.0]]}, r"offsets must be given with normals"),
    ({"target": [0.0, 0.0], "normals": [[1.0, 0.0]], "offsets": [1.0, 2.0]}, r"offsets has 2 values for 1 normals"),
    ({"target": [0.0, 0.0], "normals": [[1.0, np.nan]], "offsets": [1.0]}, r"normals\[0, 1\] is not finite"),
    ({"target": [0.0, 0.0], "weight": [1.0, np.inf]}, r"weight\[1\] is not finite"),
    ({"target": [0.0, 0.0], "normals": np.zeros((3, 3)), "offsets": np.zeros(3)}, r"normals must have shape \(n, 2\)"),
    ({"target": [0.0, 0.0], "feasibility": float("nan")}, r"feasibility is not finite"),
])
def test_qp_solve_rejects(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern) as e:
        qp.solve(**kwargs)
    one_line(e)


def test_unknown_controller_everywhere(scenarios):
    with pytest.raises(ValueError, match="unknown controller 'fancy'"):
        earshot.sim.run(scenarios / "paper-s1.toml", controllers="fancy")
    with pytest.raises(ValueError, match="unknown controller 'fancy'"):
        earshot.sweep.fields(trials=1, controllers="fancy")
    with pytest.raises(ValueError, match="scenario must be a TOML file path or a dict"):
        earshot.sim.run(42)
    with pytest.raises(ValueError, match="seed must be an integer"):
        earshot.sim.run(scenarios / "paper-s1.toml", seed=1.5)
