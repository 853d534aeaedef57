# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python tests: the command-line tools and scenarios of the build under
test (set by ctest: EARSHOT_SIM, EARSHOT_SWEEP, EARSHOT_SCENARIOS)."""
import os
import pathlib

import pytest


def _required(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail("%s is not set (ctest sets it; see python/CMakeLists.txt)" % name)
    return value


@pytest.fixture(scope="session")
def sim_cli():
    """Path of the earshot-sim binary of this build."""
    return _required("EARSHOT_SIM")


@pytest.fixture(scope="session")
def sweep_cli():
    """Path of the earshot-sweep binary of this build."""
    return _required("EARSHOT_SWEEP")


@pytest.fixture(scope="session")
def scenarios():
    """The product's scenario folder (sim_host/scenarios)."""
    return pathlib.Path(_required("EARSHOT_SCENARIOS"))
