"""Eigenmodes of the VIRM-like train against docs/method.md section 6.

Reference: the rigid-body eigenmode table of docs/method.md section 6 (Dollevoet
et al., the study reproduced), Scharfenberg couplers; tolerance 10 % (issue 4).
Modes of a group (e.g. the 7 wagons' sway modes) are compared by their median.
"""

from pathlib import Path

import numpy as np
import pytest

from railmodel.config import load_scenario
from railmodel.modes import VOCABULARY, train_modes

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "curve_braking.yaml"

#: (label, vehicle) -> reference frequency, Hz, docs/method.md section 6 (Scharfenberg column;
#: ranges as their middle: wagon roll 0.67-0.68, wagon pitch 1.1-1.2)
REFERENCE = {
    ("carbody sway", "wagon"): 0.42,
    ("carbody sway", "locomotive"): 0.48,
    ("carbody roll", "wagon"): 0.675,
    ("carbody bounce", "wagon"): 0.79,
    ("carbody bounce", "locomotive"): 0.84,
    ("carbody yaw", "wagon"): 0.84,
    ("carbody pitch", "wagon"): 1.15,
    ("carbody pitch", "locomotive"): 1.2,
    ("bogie pitch", "wagon"): 5.9,
    ("bogie roll", "wagon"): 9.3,
}
@pytest.fixture(scope="module")
def modes():
    return train_modes(load_scenario(SCENARIO, coupler="scharfenberg").train, max_frequency=12.0)


def _median(modes, label, vehicle):
    f = [m.frequency_hz for m in modes if m.label == label and m.vehicle == vehicle]
    assert f, f"no mode labelled {label!r} on a {vehicle}"
    return float(np.median(f))


@pytest.mark.parametrize("key", sorted(REFERENCE))
def test_mode_table_within_10_percent(modes, key):
    assert _median(modes, *key) == pytest.approx(REFERENCE[key], rel=0.10)


def test_labels_from_vocabulary(modes):
    assert {m.label for m in modes} <= set(VOCABULARY)
    assert {m.vehicle for m in modes} <= {"locomotive", "wagon"}


def test_longitudinal_modes_follow_the_8_mass_chain(modes):
    """Free-free chain of 8 equal masses m joined by springs k: f_n = (1/pi) sqrt(k/m) sin(n pi / 16).

    k = 1.2e8 N/m (draft gear, scenarios/couplers/scharfenberg.yaml), m = mean vehicle mass
    (88 t + 7 x 80 t) / 8 = 81 t: f_1..4 = 2.37, 4.66, 6.77, 8.61 Hz; the study's 2.4, 4.7, 6.8,
    8.7 Hz (docs/method.md section 6). Tolerance 10 % (unequal masses, bogie and wheelset participation).
    """
    m = (88000.0 + 7 * 80000.0) / 8
    analytic = np.sqrt(1.2e8 / m) / np.pi * np.sin(np.arange(1, 5) * np.pi / 16)
    longitudinal = sorted(x.frequency_hz for x in modes if x.label == "longitudinal" and x.damping_ratio < 0.5)
    np.testing.assert_allclose(longitudinal[:4], analytic, rtol=0.10)
    np.testing.assert_allclose(longitudinal[:4], [2.4, 4.7, 6.8, 8.7], rtol=0.10)


def test_modes_cli_json_is_clean(capfd):
    """`railmodel modes --json` writes JSON only on stdout (Exudyn's solver banners kept off it), one
    record per mode with the issue's keys; its wagon sway is the reference's 0.42 Hz (docs/method.md
    section 6) within the mode table's 10 % (measured 0.402 Hz)."""
    import json

    from railmodel.cli import main

    assert main(["modes", str(SCENARIO), "--json"]) == 0
    records = json.loads(capfd.readouterr().out)
    assert {"frequency_hz", "damping_ratio", "label", "vehicle"} <= set(records[0])
    sway = [r["frequency_hz"] for r in records if r["label"] == "carbody sway" and r["vehicle"] == "wagon"]
    assert float(np.median(sway)) == pytest.approx(REFERENCE[("carbody sway", "wagon")], rel=0.10)
