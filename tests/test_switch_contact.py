"""The worn 1:9 switch: the strip-wise (Kik-Piotrowski) contact keeps the wheel loads free of chatter.

Issue 10's target for the switch contact model: no wheel's load stands more
than 10 kN from its own 22 ms moving mean for longer than 0.1 s (about what a
real flange impact lasts; railmodel.evaluation.chatter_time). The
multi-Hertzian model (one Hertz ellipse per zone) misses it in the worn
switch, the strip-wise model meets it (docs/validation.md, "The switch
contact model").
"""

import pytest

from railmodel.config import load_scenario
from railmodel.simulation import simulate

from conftest import SCENARIOS

#: issue 10's target for the switch contact model, s per wheel
CHATTER_LIMIT = 0.1


def _through_the_switch(normal_contact):
    """The locomotive and one wagon coasting through the worn switch at 40 km/h: 3 s from 5 m before the
    blade tip (the locomotive's bogies pass the switch's first 28 m)."""
    setup = load_scenario(SCENARIOS / "turnout_braking.yaml", wagons=1, braking_coefficient=0.0)
    setup = setup.with_simulation(normal_contact=normal_contact, start_position=245.0)
    return simulate(setup, duration=3.0, curving=False).summary


@pytest.fixture(scope="module")
def runs():
    return {model: _through_the_switch(model) for model in ("kik_piotrowski", "hertz")}


def test_strip_contact_does_not_chatter_in_the_worn_switch(runs):
    """Every wheel within 0.1 s (measured on the shipped two-layer track at steel's contact damping,
    0.2 s/m: 0.002 s at most, 0.004 s over the 16 wheels)."""
    summary = runs["kik_piotrowski"]
    assert not summary["derailed"]
    assert summary["max_chatter_s"] <= CHATTER_LIMIT


def test_multi_hertzian_contact_chatters_in_the_worn_switch(runs):
    """The same run with one Hertz ellipse per zone: a wheel chatters beyond
    0.1 s (measured on the two-layer track at 0.2 s/m: 1.91 s; 2.28 s over the 16 wheels), the case the
    strip-wise model mends."""
    summary = runs["hertz"]
    assert summary["max_chatter_s"] > CHATTER_LIMIT
    assert summary["total_chatter_s"] > 3 * runs["kik_piotrowski"]["total_chatter_s"]
