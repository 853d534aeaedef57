# SPDX-License-Identifier: MIT
"""earshot.sim.run against earshot-sim run: for the same scenario and seed the summary is the
same JSON document, byte for byte (and every number equal), for both paper scenarios and for a
scenario given as a dict; traced trials equal the CLI's --trace CSV files value for value."""
import csv
import json
import math
import subprocess

import numpy as np
import pytest

import earshot
from earshot import sim


def cli_run(sim_cli, scenario, tmp_path, *args):
    out = tmp_path / "cli.json"
    r = subprocess.run([sim_cli, "run", str(scenario), "--json", str(out), *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out.read_text(), r.stdout


def assert_same_numbers(a, b, where="$"):
    """Every value equal with ==, types too (an int is not a float)."""
    assert type(a) is type(b), where
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            assert_same_numbers(a[k], b[k], where + "." + k)
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_numbers(x, y, "%s[%d]" % (where, i))
    else:
        assert a == b, where


@pytest.mark.parametrize("name,trials,seed,args", [
    ("paper-s1", 12, 7, {}),
    ("paper-s2", 12, 3, {}),
    ("paper-s2", 9, 11, {"controllers": "paper", "detector": "paper"}),
    ("paper-s1", 10, 5, {"controllers": "elliptical-plus,circular", "shard": "2/3"}),
])
def test_summary_is_the_clis_json_bit_for_bit(sim_cli, scenarios, tmp_path, name, trials, seed, args):
    path = scenarios / (name + ".toml")
    flags = ["--trials", str(trials), "--seed", str(seed), "--jobs", "2"]
    if "controllers" in args:
        flags += ["--controller", args["controllers"]]
    if "detector" in args:
        flags += ["--detector", args["detector"]]
    if "shard" in args:
        flags += ["--shard", args["shard"]]
    text, table = cli_run(sim_cli, path, tmp_path, *flags)
    r = sim.run(path, trials=trials, seed=seed, jobs=2, **args)
    assert r.json == text
    assert_same_numbers(r.summary, json.loads(text))
    assert r.table == table
    # The per-trial arrays hold the same values as the summary's records.
    for c, body in r.summary["controllers"].items():
        arrays = r.trials[c]
        for i, rec in enumerate(body["per_trial"]):
            for key, value in rec.items():
                got = arrays[key][i].item()
                if value is None:
                    assert not math.isfinite(got), (c, i, key)
                else:
                    assert got == value, (c, i, key)


def test_results_do_not_depend_on_jobs_or_tracing(scenarios):
    path = scenarios / "paper-s2.toml"
    a = sim.run(path, trials=6, seed=2, jobs=1)
    b = sim.run(path, trials=6, seed=2, jobs=2, trace=True)
    assert a.json == b.json
    assert set(b.traces["elliptical"]) == set(range(6))


def test_dict_scenario_equals_its_toml_file(sim_cli, scenarios, tmp_path):
    scenario = {
        "name": "dict-field",
        "description": "a scenario given as a dict",
        "arena": {"width_m": 8.0, "height_m": 5.0, "boundary_walls": True},
        "walls": [{"from": [4.0, 0.0], "to": [4.0, 2.5]}],
        "obstacles": [{"center": [2.0, 2.0], "radius_m": 0.3, "d_base_m": 0.15},
                      {"center": np.array([6.0, 3.0]), "radius_m": 0.4, "d_base_m": 0.2}],
        "start": {"position": [0.8, 1.0], "heading_rad": 0.1, "speed_mps": 0.0},
        "route": {"waypoints": [[3.0, 3.5], [7.0, 1.0]], "reach_tolerance_m": 0.25, "time_limit_s": 50.0},
        "controller": {"c1": 2.5, "ellipse_aspect": 1.6},
        "audio": {"timeline": [[2.0, 6.0]], "render": "synthetic", "seed": 4},
    }
    toml = tmp_path / "dict-field.toml"
    toml.write_text(sim.scenario_toml(scenario))
    text, _ = cli_run(sim_cli, toml, tmp_path, "--trials", "8", "--seed", "4", "--jobs", "2")
    r = sim.run(scenario, trials=8, seed=4, jobs=2)
    assert r.json == text
    assert r.summary["scenario"] == "dict-field"
    assert sim.load_scenario(scenario)["obstacles"][1] == (6.0, 3.0, 0.4, 0.2)


def test_scenario_file_through_a_dict_is_the_same_study(scenarios):
    tomllib = pytest.importorskip("tomllib")
    path = scenarios / "paper-s2.toml"
    with open(path, "rb") as f:
        as_dict = tomllib.load(f)
    assert sim.run(as_dict, trials=5, seed=9).summary == sim.run(path, trials=5, seed=9).summary


def test_traced_obstacles_are_the_trials_geometry(sim_cli, scenarios, tmp_path):
    path = scenarios / "paper-s1.toml"
    out = tmp_path / "geo"
    r = subprocess.run([sim_cli, "run", str(path), "--trials", "3", "--seed", "4", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    geometry = json.loads((out / "geometry.json").read_text())
    res = sim.run(path, trials=3, seed=4, trace=[1], controllers="circular")
    expected = [[o["center"][0], o["center"][1], o["radius_m"], o["d_base_m"]] for o in geometry["trials"][1]["obstacles"]]
    assert res.traces["circular"][1]["obstacles"].tolist() == expected


def test_dict_strings_and_numpy_values_reach_the_parser_unchanged(scenarios):
    name = 'quote " backslash \\ tab \t snowman \u2603 face \U0001F600 del \x7f'
    scenario = {"name": name, "obstacles": [{"center": np.float32([2.0, 2.5]), "radius_m": np.float64(0.3)}],
                "start": {"position": [0.5, 0.5]}, "route": {"waypoints": np.array([[4.0, 4.0]])},
                "perturbation": {"center_factor": np.int64(0)}}
    r = sim.run(scenario, trials=1, controllers="circular")
    assert r.summary["scenario"] == name
    assert sim.load_scenario(scenario)["obstacles"] == [(2.0, 2.5, 0.3, 0.0)]


def read_trace(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {h: np.array([float(r[i]) if r[i] != "" else np.nan for r in body]) for i, h in enumerate(header)}
    return cols


def test_traces_equal_the_clis_csv_traces(sim_cli, scenarios, tmp_path):
    path = scenarios / "paper-s2.toml"
    out = tmp_path / "trace"
    r = subprocess.run([sim_cli, "run", str(path), "--trials", "3", "--seed", "7", "--jobs", "2", "--out", str(out),
                        "--trace"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    res = sim.run(path, trials=3, seed=7, jobs=2, trace=[0, 2])
    assert set(res.traces["circular"]) == {0, 2}
    for controller in sim.CONTROLLERS:
        for t in (0, 2):
            cli = read_trace(out / ("trace_%s_t%04d.csv" % (controller, t)))
            py = res.traces[controller][t]
            np.testing.assert_array_equal([float("%.9g" % t) for t in py["t_s"]], cli["t_s"])  # as printed
            # %.9g round-trips a float32: the CSV's value is the float32 the loop produced.
            for k, col in enumerate(["x", "y", "v", "theta"]):
                np.testing.assert_array_equal(py["state"][:, k], cli[col].astype(np.float32))
            np.testing.assert_array_equal(py["u_nom"][:, 0], cli["a_nom"].astype(np.float32))
            np.testing.assert_array_equal(py["u"][:, 1], cli["omega"].astype(np.float32))
            np.testing.assert_array_equal(py["z"], cli["z"].astype(np.float32))
            for i in range(2):
                np.testing.assert_array_equal(py["h1"][:, i], cli["h1_%d" % i].astype(np.float32))
                np.testing.assert_array_equal(py["lg_h2"][:, i, 1], cli["lg_omega_%d" % i].astype(np.float32))
                np.testing.assert_array_equal(py["rhs"][:, i], cli["rhs_%d" % i].astype(np.float32))
            assert py["state"].shape[0] == res.trials[controller]["ticks"][t]


def test_risk_timeline(scenarios):
    r = sim.run(scenarios / "paper-s2.toml", trials=1, controllers="nominal")
    z = r.risk["z"]
    assert z.dtype == np.float32 and len(z) == 601
    assert z[:25].max() == 0.0 and z[40:85].min() == 1.0  # jackhammer 3-9 s, detected after a delay
    assert r.risk["uses_detector"] and len(r.risk["hops"]["state"]) > 0
    assert "robust detector" in r.risk["description"]


def test_errors_are_the_products_messages(scenarios, tmp_path):
    path = scenarios / "paper-s1.toml"
    with pytest.raises(ValueError, match="^controllers: unknown controller 'fancy'"):
        sim.run(path, controllers="fancy")
    with pytest.raises(ValueError, match="trials must be in 1..10000000"):
        sim.run(path, trials=0)
    with pytest.raises(ValueError, match="shard wants K/N"):
        sim.run(path, shard="3/2")
    with pytest.raises(ValueError, match="detector must be paper or robust"):
        sim.run(path, detector="energy")
    with pytest.raises(FileNotFoundError, match="cannot open scenario file"):
        sim.run(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(path.read_text().replace("c1 = 3.0", "c1 = \"x\""))
    with pytest.raises(ValueError, match=r"bad.toml:\d+: 'controller.c1' must be a number, not a string"):
        sim.run(bad)
    with pytest.raises(ValueError, match=r"unknown key 'route.speed'"):
        sim.run({"name": "x", "route": {"speed": 1.0}})
    with pytest.raises(FileNotFoundError, match="audio file not found"):
        sim.run(path, audio=tmp_path / "none.wav")
    with pytest.raises(ValueError, match="trace: trial 5"):
        sim.run(path, trials=2, trace=[5])
