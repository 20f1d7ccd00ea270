"""``railmodel quasistatic`` on the shipped scenarios against docs/method.md section 6.

The scenarios are the study's (VIRM-like locomotive 88 t + 7 wagons 80 t,
A = 9.5 m, B = 2.405 m, D = 1.148 m, 40 km/h, R = 260 m, no cant).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railmodel.cli import main

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def run_json(capsys, *args):
    assert main(["quasistatic", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def wheel(out, vehicle, bogie):
    return next(w for w in out["wheels"] if w["vehicle"] == vehicle and w["bogie"] == bogie)


def test_json_keys(capsys):
    out = run_json(capsys, SCENARIOS / "turnout_braking.yaml")
    for key in ("coupler_force_N", "coupler_angle_deg", "Y_N", "Q_N", "Y_Q", "nadal_limit", "governing_wheel", "wheels"):
        assert key in out
    for w in out["wheels"]:
        assert {"vehicle", "bogie", "coupler_angle_deg", "Y_N", "Q_N", "Y_Q"} <= set(w)
    # the governing wheel is the largest Y/Q of all assessed wheels
    assert out["Y_Q"] == pytest.approx(max(w["Y_Q"] for w in out["wheels"]))
    # the quasi-static wheel unloading (railmodel.quasistatic.wheel_unloading) against EN 14363's 60 %
    u = out["unloading"]
    assert u["limit"] == 0.6 and 0.0 < u["Delta_Q_Q0"] < 0.6 and u["margin"] == pytest.approx(0.6 - u["Delta_Q_Q0"])
    assert u["side"] in ("left", "right") and u["bogie"] in (0, 1)


def test_turnout_locomotive_rear_bogie(capsys):
    """docs/method.md section 6: turnout, locomotive rear bogie outer wheel, 40 km/h:
    Y/Q = 0.085 (+-0.005) coasting, 0.23 (+-0.01) at mu = 0.4; entry coupler angle 7.14 deg (+-0.03)."""
    coasting = wheel(run_json(capsys, SCENARIOS / "turnout_braking.yaml", "--braking", 0.0), 0, 1)
    assert coasting["Y_Q"] == pytest.approx(0.085, abs=0.005)
    braking = run_json(capsys, SCENARIOS / "turnout_braking.yaml", "--braking", 0.4, "--speed-kmh", 40)
    loco = wheel(braking, 0, 1)
    assert loco["Y_Q"] == pytest.approx(0.23, abs=0.01)
    assert abs(loco["coupler_angle_deg"]) == pytest.approx(7.14, abs=0.03)
    assert braking["nadal_limit"] == pytest.approx(0.675, abs=1e-3)


def test_curve_braking_figures(capsys):
    """docs/method.md section 6, curve R = 260 m, mu = 0.4: F_c1 = 298 kN (+-1), steady coupler angle
    2.75 deg (+-0.02) and Y = 16.7 kN (+-0.15) at the wagon's front bogie."""
    out = run_json(capsys, SCENARIOS / "curve_braking.yaml")
    first_wagon = wheel(out, 1, 0)
    assert -first_wagon["coupler_force_N"] == pytest.approx(298e3, abs=1e3)
    assert abs(first_wagon["coupler_angle_deg"]) == pytest.approx(2.75, abs=0.02)
    assert first_wagon["Y_N"] == pytest.approx(16.7e3, abs=150)


def test_buffer_chain_uses_headstock_geometry(capsys):
    """Buffers and chain act at the headstocks: L = 2 x 3.70 m + 1.24 m, so the steady-curve
    angle is L_v / (2R) = (19 + 7.40 + 1.24) / 520 rad = 3.05 deg (eq. (11), constant radius)."""
    out = run_json(capsys, SCENARIOS / "curve_braking.yaml", "--coupler", "buffer-chain")
    assert abs(wheel(out, 1, 0)["coupler_angle_deg"]) == pytest.approx(np.degrees(27.64 / 520), abs=0.02)


def test_map_png_and_csv(tmp_path, capsys):
    png = tmp_path / "map.png"
    assert main(["quasistatic", str(SCENARIOS / "turnout_braking.yaml"), "--map", str(png)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert png.stat().st_size > 10_000
    table = np.loadtxt(png.with_suffix(".csv"), delimiter=",")
    assert table.shape == (200 * 200, 5)
    # the map's point nearest to 40 km/h, mu = 0.4 equals the single assessment there
    i = np.argmin(np.hypot(table[:, 0] - 40, (table[:, 1] - 0.4) * 100))
    speed, mu, yq = table[i, :3]
    single = run_json(capsys, SCENARIOS / "turnout_braking.yaml", "--speed-kmh", speed, "--braking", mu)
    assert yq == pytest.approx(single["Y_Q"], rel=1e-5)


def test_errors_are_one_line_without_traceback(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "railmodel", "quasistatic", str(SCENARIOS / "turnout_braking.yaml"), "--braking", "0.9"],
        capture_output=True, text=True,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "turnout_braking.yaml: braking_coefficient: 0.9 exceeds the adhesion limit" in result.stderr


def test_help_explains_every_option(capsys):
    with pytest.raises(SystemExit):
        main(["quasistatic", "--help"])
    text = capsys.readouterr().out
    for option in ("--speed-kmh", "--braking", "--traction", "--coupler", "--json", "--map", "--method"):
        assert option in text


def test_unloading_map_is_the_assessment_at_each_point():
    """The wheel-unloading map (railmodel.scenario.unloading_map) holds, at each grid point, the unloading of
    the scenario assessed at that speed and braking coefficient (same computation: 1e-12)."""
    import dataclasses

    from railmodel.config import load_scenario
    from railmodel.scenario import assess_scenario, unloading_map

    setup = load_scenario(SCENARIOS / "curve_braking.yaml")
    m = unloading_map(setup, points=2)
    grid = setup.scenario.quasistatic_map
    assert m.Y_Q.shape == (2, 2) and m.speeds[-1] == grid.speeds[1] and m.braking_coefficients[-1] == grid.braking[1]
    scenario = setup.scenario.model_copy(update={"speed": float(m.speeds[1]), "braking_coefficient": 0.6})
    assert m.Y_Q[1, 1] == pytest.approx(assess_scenario(dataclasses.replace(setup, scenario=scenario)).unloading,
                                        rel=1e-12)
    assert m.Y_Q[1, 1] > m.Y_Q[0, 0]  # faster and braking harder unloads more
