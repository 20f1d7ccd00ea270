"""Fixtures shared by several test files."""

import os

if "PYTEST_XDIST_WORKER" in os.environ:  # the workers share the cores: one numba thread each (before numba loads)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import dataclasses  # noqa: E402
from pathlib import Path

import pytest

from railmodel.config import load_scenario
from railmodel.config.loader import TrainSetup
from railmodel.curving import RIGID_TRACK_CONTACT_DAMPING

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture(scope="module")
def temporary_table_cache(tmp_path_factory):
    """Contact tables built by a test module go to a temporary cache, not the user's."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RAILMODEL_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
        yield


@pytest.fixture(scope="module")
def wagon_setup():
    """The curve scenario (R 260 m) with its train replaced by one VIRM-like wagon, no braking, on the rigid
    track with the rigid track's contact damping (railmodel.curving.RIGID_TRACK_CONTACT_DAMPING): the basis of
    the steady-curving solve and of the analytic references the dynamic tests compare with."""
    setup = load_scenario(SCENARIOS / "curve_braking.yaml", braking_coefficient=0.0)
    setup = setup.with_simulation(track_model="rigid", contact_damping=RIGID_TRACK_CONTACT_DAMPING)
    wagon = next(v for v in setup.train.vehicles if v.name == "VIRM-like wagon")
    train = TrainSetup("one VIRM-like wagon", (wagon,), ("none",), (), setup.train.file)
    return dataclasses.replace(setup, train=train)
