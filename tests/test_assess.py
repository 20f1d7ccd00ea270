"""The quick assessment: DMC interpolated from a stored sweep, the conservative envelope, `railmodel assess`.

The stored sweep is synthetic: a stand-in run function (signature of
:func:`railmodel.sweep.run_one`) returns the analytic DMC field

    DMC(V, mu) = 1.1 + 0.01 V + 0.8 mu + 0.005 V mu      (V in km/h)

which is bilinear in (V, mu), so bilinear interpolation between grid runs
reproduces it exactly: reference = the analytic value, tolerance 1e-12
(float rounding only).
"""

import json
from pathlib import Path

import pytest

from railmodel.cli import main
from railmodel.config import load_scenario
from railmodel.scenario import assess_scenario
from railmodel.sweep import (SHIPPED_STUDY, SweepError, dmc_from_sweep, load_cube, quick_assessment, run_key, run_sweep,
                             sweep_grid)

ROOT = Path(__file__).resolve().parents[1]
TURNOUT = ROOT / "scenarios" / "turnout_braking.yaml"
SPEEDS, BRAKING = [30.0, 50.0, 70.0], [0.0, 0.3, 0.6]
FAILED = (70.0, 0.6)  # the stand-in raises there: a failed run
DERAILED = (70.0, 0.3)


def dmc_field(speed_kmh, braking):
    return 1.1 + 0.01 * speed_kmh + 0.8 * braking + 0.005 * speed_kmh * braking


def dmc_h_field(speed_kmh, braking):
    """The stand-in's DMC on the wheelset basis: another bilinear field (the bogie basis: 0.8 x it)."""
    return 0.9 + 0.004 * speed_kmh + 0.5 * braking


def dmc_curving_field(speed_kmh, braking):
    """The stand-in's DMC over the steady-curving estimate: a third bilinear field."""
    return 1.0 + 0.002 * speed_kmh + 0.3 * braking


def standin(scenario_path, speed_kmh, braking, coupler, duration, out_dir):
    if (speed_kmh, braking) == FAILED:
        raise RuntimeError("diverged on purpose")
    qs = 0.1 + 0.2 * braking
    derailed = (speed_kmh, braking) == DERAILED
    return {"quasi_static_Y_Q": qs, "dmc": dmc_field(speed_kmh, braking), "max_Y_Q": qs * dmc_field(speed_kmh, braking),
            "dmc_H": dmc_h_field(speed_kmh, braking), "dmc_bogie": 0.8 * dmc_h_field(speed_kmh, braking),
            "curving_Y_Q": 0.3 + 0.1 * braking, "dmc_curving": dmc_curving_field(speed_kmh, braking),
            "dmc_unloading": 1.5 + 0.01 * speed_kmh,
            "derailed": derailed, "derailment": {"cause": "flange climb", "time_s": 1.0} if derailed else None}


@pytest.fixture(scope="module")
def stored_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("assess") / "sweep"
    run_sweep(sweep_grid([TURNOUT], SPEEDS, BRAKING, ["scharfenberg"]), out, workers=0, run_fn=standin,
              progress=False)
    return out


@pytest.mark.parametrize("speed, braking, n_runs", [
    (40.0, 0.4, 4),     # inside a cell: bilinear between 4 runs
    (30.0, 0.0, 1),     # a grid point
    (50.0, 0.45, 2),    # on a grid line: linear between 2 runs
    (36.7, 0.12, 4),
    (39.99996, 0.4, 2),  # a scenario's 11.1111 m/s is the grid's 40 km/h within 0.01 %: still inside the cell
])
def test_interpolated_dmc_reproduces_bilinear_field(stored_sweep, speed, braking, n_runs):
    est = dmc_from_sweep(load_cube(stored_sweep), "turnout_braking", "scharfenberg", speed, braking)
    assert est.method == "interpolated"
    assert est.value == pytest.approx(dmc_field(speed, braking), abs=1e-12)
    assert len(est.runs) == (4 if speed == 39.99996 else n_runs)


def test_envelope_outside_grid_and_around_unusable_runs(stored_sweep):
    cube = load_cube(stored_sweep)
    # largest DMC of the finished, not derailed runs: 70 km/h x 0 (the failed 70 x 0.6 and derailed 70 x 0.3
    # are left out), 50 x 0.6 = 1.1 + 0.5 + 0.48 + 0.15 = 2.23 > 70 x 0 = 1.8
    envelope = dmc_field(50.0, 0.6)
    out = dmc_from_sweep(cube, "turnout_braking", "scharfenberg", 80.0, 0.2)
    assert (out.method, out.value) == ("envelope", pytest.approx(envelope, abs=1e-12))
    assert "outside the sweep's grid" in out.reason and out.runs == (run_key("turnout_braking", "scharfenberg", 50, 0.6),)
    near_failed = dmc_from_sweep(cube, "turnout_braking", "scharfenberg", 60.0, 0.5)
    assert near_failed.method == "envelope"
    assert "70 km/h x 0.3: derailed" in near_failed.reason and "70 km/h x 0.6: failed" in near_failed.reason
    # a coupler the sweep has not run: the case's envelope
    assert dmc_from_sweep(cube, "turnout_braking", "buffer_chain", 40.0, 0.4).method == "envelope"
    with pytest.raises(SweepError, match="no case 'curve_braking'"):
        dmc_from_sweep(cube, "curve_braking", "scharfenberg", 40.0, 0.4)


def test_cli_assess_json(stored_sweep, capsys):
    """`railmodel assess --json`: quasi-static Y/Q of assess_scenario, x the interpolated DMC, margin to Nadal."""
    rc = main(["assess", str(TURNOUT), "--speed-kmh", "40", "--braking", "0.4", "--sweep", str(stored_sweep),
               "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    reference = assess_scenario(load_scenario(TURNOUT, speed=40 / 3.6, braking_coefficient=0.4))
    assert out["quasi_static_Y_Q"] == pytest.approx(reference.governing.Y_Q, rel=1e-12)
    assert out["dmc"] == pytest.approx(dmc_field(40.0, 0.4), abs=1e-12)
    assert out["dmc_method"] == "interpolated" and out["case"] == "turnout_braking"
    assert out["estimated_dynamic_Y_Q"] == pytest.approx(reference.governing.Y_Q * dmc_field(40.0, 0.4), rel=1e-12)
    assert out["margin_to_nadal"] == pytest.approx(reference.nadal_limit - out["estimated_dynamic_Y_Q"], rel=1e-12)


def test_cli_assess_text_says_envelope(stored_sweep, capsys):
    rc = main(["assess", str(TURNOUT), "--speed-kmh", "80", "--braking", "0.4", "--sweep", str(stored_sweep)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "CONSERVATIVE ENVELOPE" in text and "outside the sweep's grid" in text
    assert f"{dmc_field(50.0, 0.6):.3f}" in text


def test_cli_assess_errors(stored_sweep, tmp_path, capsys):
    assert main(["assess", str(TURNOUT), "--sweep", str(stored_sweep), "--case", "curve_braking"]) == 2
    assert "no case 'curve_braking'" in capsys.readouterr().err
    assert main(["assess", str(TURNOUT), "--sweep", str(tmp_path)]) == 2
    assert "not a sweep directory" in capsys.readouterr().err


def test_assess_on_each_basis(stored_sweep, capsys):
    """Each basis reads its own DMC column: the wheelset and bogie fields are reproduced as exactly as the wheel one."""
    rc = main(["assess", str(TURNOUT), "--speed-kmh", "40", "--braking", "0.4", "--sweep", str(stored_sweep),
               "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    qs = out["quasi_static_Y_Q"]
    assert out["judged_by_nadal"] == "wheel" and out["bases"]["wheel"]["dmc"] == out["dmc"]
    assert out["bases"]["wheelset"]["dmc"] == pytest.approx(dmc_h_field(40.0, 0.4), abs=1e-12)
    assert out["bases"]["bogie"]["dmc"] == pytest.approx(0.8 * dmc_h_field(40.0, 0.4), abs=1e-12)
    assert out["bases"]["bogie"]["estimated_dynamic_quotient"] == pytest.approx(qs * 0.8 * dmc_h_field(40.0, 0.4),
                                                                                 rel=1e-12)
    rc = main(["assess", str(TURNOUT), "--speed-kmh", "40", "--braking", "0.4", "--sweep", str(stored_sweep)])
    text = capsys.readouterr().out
    assert "per wheelset" in text and f"DMC {dmc_h_field(40.0, 0.4):.3f}" in text


def test_assess_on_the_curving_basis(stored_sweep, monkeypatch):
    """With ``curving``, the steady-curving estimate times the sweep's dmc_curving (the solve replaced by a
    stand-in here: tests/test_curving.py checks it); without, that basis says how to get it."""
    import railmodel.curving

    setup = load_scenario(TURNOUT, braking_coefficient=0.4)
    out = quick_assessment(setup, stored_sweep)
    assert out["bases"]["curving"]["dmc"] is None
    assert "railmodel assess --curving" in out["bases"]["curving"]["dmc_note"]
    monkeypatch.setattr(railmodel.curving, "curving_estimate",
                        lambda setup: {"curving_Y_Q": 0.25, "curving_wheel": None, "curving_note": ""})
    out = quick_assessment(setup, stored_sweep, curving=True)
    b = out["bases"]["curving"]
    dmc = dmc_curving_field(setup.scenario.speed * 3.6, 0.4)
    assert b["dmc"] == pytest.approx(dmc, abs=1e-6)  # the scenario's 11.1111 m/s inside the cell
    assert b["estimated_dynamic_quotient"] == pytest.approx(0.25 * b["dmc"], rel=1e-12)
    assert out["curving_Y_Q"] == 0.25


def test_assess_unloading(stored_sweep):
    """The quasi-static unloading of the scenario times the sweep's dmc_unloading (the stand-in's field
    1.5 + 0.01 V, linear: exact inside a cell), against EN 14363's 60 %."""
    setup = load_scenario(TURNOUT, braking_coefficient=0.4)
    out = quick_assessment(setup, stored_sweep)
    u = out["unloading"]
    dmc = 1.5 + 0.01 * setup.scenario.speed * 3.6
    assert u["quasi_static"] == pytest.approx(assess_scenario(setup).unloading, rel=1e-12)
    assert u["dmc"] == pytest.approx(dmc, rel=1e-9)
    assert u["estimated"] == pytest.approx(u["quasi_static"] * u["dmc"], rel=1e-12)
    assert u["margin"] == pytest.approx(0.6 - u["estimated"], rel=1e-12)


def test_summary_csv_alone_is_a_sweep(stored_sweep, tmp_path):
    """A directory holding only summary.csv (as the shipped study) gives the same DMCs as the run records."""
    only = tmp_path / "table_only"
    only.mkdir()
    (only / "summary.csv").write_text((stored_sweep / "summary.csv").read_text())
    for basis in ("dmc", "dmc_H", "dmc_bogie", "dmc_curving"):
        for speed, braking in ((40.0, 0.4), (80.0, 0.2), (60.0, 0.5)):  # inside; outside the grid; by the failed run
            a = dmc_from_sweep(load_cube(stored_sweep), "turnout_braking", "scharfenberg", speed, braking, basis)
            b = dmc_from_sweep(load_cube(only), "turnout_braking", "scharfenberg", speed, braking, basis)
            assert (b.value, b.method, b.runs) == (pytest.approx(a.value, abs=1e-12), a.method, a.runs)
    (only / "summary.csv").write_text("speed,braking\n1,2\n")
    with pytest.raises(SweepError, match="no column case"):
        load_cube(only)


def test_assess_without_sweep_uses_the_shipped_study():
    """No --sweep: the DMC of the shipped study's table (docs/study/summary.csv) at the scenario's grid point."""
    import pandas as pd

    table = pd.read_csv(SHIPPED_STUDY / "summary.csv")
    row = table[(table.case == "turnout_braking") & (table.coupler == "scharfenberg") & (table.speed_kmh == 40.0)
                & (table.braking == 0.4)]
    out = quick_assessment(load_scenario(TURNOUT))
    assert out["shipped_study"] and out["case"] == "turnout_braking"
    assert out["dmc"] == pytest.approx(float(row["dmc"].iloc[0]), rel=1e-12)
    assert out["dmc_method"] == "interpolated"
