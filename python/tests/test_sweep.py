# SPDX-License-Identifier: MIT
"""earshot.sweep against earshot-sweep: the same options and seed give the document its --json
writes, value for value (random fields and random sites)."""
import json
import subprocess

import pytest

from earshot import sweep


def cli(sweep_cli, tmp_path, *args):
    out = tmp_path / "sweep.json"
    r = subprocess.run([sweep_cli, *args, "--json", str(out)], capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr  # 1: a barrier controller entered a radius (a finding, not an error)
    return json.loads(out.read_text())


@pytest.mark.parametrize("risk", ["switching", "off"])
def test_fields_equal_the_cli(sweep_cli, tmp_path, risk):
    expected = cli(sweep_cli, tmp_path, "--trials", "24", "--seed", "5", "--jobs", "2", "--risk", risk,
                   "--max-obstacles", "8")
    got = sweep.fields(trials=24, seed=5, jobs=2, risk=risk, max_obstacles=8)
    assert got == expected
    assert [c["name"] for c in got["controllers"]] == ["circular", "elliptical", "circular-plus", "elliptical-plus"]


def test_fields_replay_and_controllers(sweep_cli, tmp_path):
    expected = cli(sweep_cli, tmp_path, "--replay", "11", "12", "--controllers", "elliptical-plus", "--jobs", "1")
    assert sweep.fields(replay=[11, 12], controllers=["elliptical-plus"], jobs=1) == expected


def test_sites_equal_the_cli(sweep_cli, tmp_path):
    expected = cli(sweep_cli, tmp_path, "sites", "--sites", "6", "--seed", "2", "--jobs", "2", "--no-progress",
                   "--controllers", "elliptical-plus")
    got = sweep.sites(sites=6, seed=2, jobs=2, controllers="elliptical-plus")
    assert got == expected


def test_bad_arguments():
    with pytest.raises(ValueError, match="trials must be in"):
        sweep.fields(trials=0)
    with pytest.raises(ValueError, match="controllers: unknown controller 'bogus'"):
        sweep.fields(trials=1, controllers="bogus")
    with pytest.raises(ValueError, match="risk must be"):
        sweep.fields(trials=1, risk="sometimes")
    with pytest.raises(ValueError, match="cell_m"):
        sweep.sites(sites=1, cell_m=0.0)
    with pytest.raises(ValueError, match="jobs"):
        sweep.sites(sites=1, jobs=-3)
