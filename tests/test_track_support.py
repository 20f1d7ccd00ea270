"""The track's support: beam-on-foundation receptance against its analytic limit, and the shipped sections' fit.

References:
- static point stiffness of an infinite Euler-Bernoulli beam on a Winkler
  foundation of modulus k (N/m^2): 2 k / beta = 8 EI beta^3, beta^4 = k / (4 EI)
  (Hetenyi, Beams on Elastic Foundation, 1946; Knothe and Grassie 1993);
- the shipped co-running sections (scenarios/tracks/*.yaml ``support``) are
  the fit of :func:`co_running_section` to the component data of
  docs/track_data.md (railFE's UIC60 / B90 set), per rail x 2, and their
  ``two_layer_support`` the fit of :func:`two_layer_section`;
- a rigid pad makes the two-layer chain one mass (rail and sleeper) on the
  ballast, ``1 / (k_b + i omega c_b - (m_r + m_s) omega**2)``.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from railmodel.track.support import co_running_section, point_receptance, two_layer_receptance, two_layer_section

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
E_STEEL = 210e9  # Pa
#: docs/track_data.md: 60E1 (UIC60) rail, B90 sleepers at 0.6 m, pad 200 MN/m, ballast 40 MN/m per rail seat
VERTICAL = dict(bending_stiffness=E_STEEL * 3055e-8, rail_mass=7850.0 * 76.9e-4, pad_stiffness=200e6,
                pad_damping=28e3, sleeper_mass=177.5, ballast_stiffness=40e6, ballast_damping=47e3, spacing=0.6)
#: lateral: rail I_lat 513 cm^4, fastening 30 MN/m and 50 kN s/m, ballast 25 MN/m and 40 kN s/m per rail seat
LATERAL = dict(VERTICAL, bending_stiffness=E_STEEL * 513e-8, pad_stiffness=30e6, pad_damping=50e3,
               ballast_stiffness=25e6, ballast_damping=40e3)


def test_static_stiffness_is_winklers():
    k = 40e6 / 0.6  # N/m^2: the ballast smeared over the sleeper spacing, pad rigid
    EI = E_STEEL * 3055e-8
    beta = (k / (4 * EI)) ** 0.25
    static = 1.0 / point_receptance(0.0, bending_stiffness=EI, rail_mass=0.0, pad_stiffness=1e18, pad_damping=0.0,
                                    sleeper_mass=0.0, ballast_stiffness=40e6, ballast_damping=0.0, spacing=0.6).real
    assert static == pytest.approx(2 * k / beta, rel=1e-6)
    assert static == pytest.approx(8 * EI * beta ** 3, rel=1e-6)


@pytest.mark.parametrize("track", ["curve_r260.yaml", "s_curve_r150.yaml", "turnout_1_9.yaml"])
def test_shipped_sections_are_the_fit(track):
    support = yaml.safe_load((SCENARIOS / "tracks" / track).read_text())["support"]
    vertical, lateral = co_running_section(**VERTICAL), co_running_section(**LATERAL)
    half = 0.75  # m, half the distance of the contact points (1.5 m)
    expected = {
        "vertical_stiffness": 2 * vertical.stiffness, "vertical_mass": 2 * vertical.mass,
        "vertical_damping": 2 * vertical.damping, "lateral_stiffness": 2 * lateral.stiffness,
        "lateral_mass": 2 * lateral.mass, "lateral_damping": 2 * lateral.damping,
        "roll_stiffness": 2 * vertical.stiffness * half ** 2, "roll_inertia": 2 * vertical.mass * half ** 2,
        "roll_damping": 2 * vertical.damping * half ** 2,
    }
    for key, value in expected.items():
        assert float(support[key]) == pytest.approx(value, rel=0.01), key
    assert vertical.peak_frequency == pytest.approx(63.2, abs=0.5)


def test_two_layer_chain_with_a_rigid_pad_is_one_mass():
    omega = 2 * np.pi * np.array([0.0, 10.0, 63.0, 400.0])
    alpha = two_layer_receptance(omega, rail_mass=40.0, pad_stiffness=1e18, pad_damping=0.0, sleeper_mass=460.0,
                                 ballast_stiffness=1.2e8, ballast_damping=1.6e5)
    one_mass = 1.0 / (1.2e8 + 1j * omega * 1.6e5 - 500.0 * omega ** 2)
    np.testing.assert_allclose(alpha, one_mass, rtol=1e-6)


@pytest.mark.parametrize("track", [VERTICAL, LATERAL], ids=["vertical", "lateral"])
def test_two_layer_fit_follows_the_receptance(track):
    """The two-layer fit against the rail's receptance, 2-1000 Hz: static stiffness exact, magnitude within 40 %
    (measured: 36 % vertically near the rail-on-pad resonance at 390 Hz, 12 % laterally), phase within 0.5 rad
    (0.48, 0.25). The one-layer section, for comparison, is more than 5 times too stiff at 400 Hz (6-18 times
    over 300-500 Hz): the band in which a wheel rings on the contact stiffness."""
    fit = two_layer_section(**track)
    assert fit.stiffness == pytest.approx(1.0 / point_receptance(0.0, **track).real, rel=1e-9)
    f = np.geomspace(2.0, 1000.0, 300)
    error = np.log(fit.receptance(2 * np.pi * f) / point_receptance(2 * np.pi * f, **track))
    assert np.abs(error.real).max() < np.log(1.4)
    assert np.abs(error.imag).max() < 0.5
    one = co_running_section(**track)
    w = 2 * np.pi * 400.0
    assert abs(point_receptance(w, **track)) > 5 * abs(1.0 / (one.stiffness + 1j * w * one.damping - one.mass * w ** 2))


@pytest.mark.parametrize("track", ["curve_r260.yaml", "s_curve_r150.yaml", "turnout_1_9.yaml"])
def test_shipped_two_layer_sections_are_the_fit(track):
    layers = yaml.safe_load((SCENARIOS / "tracks" / track).read_text())["two_layer_support"]
    vertical, lateral = two_layer_section(**VERTICAL), two_layer_section(**LATERAL)
    half2 = 0.75 ** 2  # m^2, the contact points at +-0.75 m
    for layer, (mass, stiffness, damping) in (("rail", ("rail_mass", "pad_stiffness", "pad_damping")),
                                              ("sleeper", ("sleeper_mass", "ballast_stiffness", "ballast_damping"))):
        for key, value in (("mass", mass), ("stiffness", stiffness), ("damping", damping)):
            v, lat = getattr(vertical, value), getattr(lateral, value)
            roll_key = "roll_inertia" if key == "mass" else f"roll_{key}"
            for name, expected in ((f"vertical_{key}", 2 * v), (f"lateral_{key}", 2 * lat), (roll_key, 2 * v * half2)):
                assert float(layers[layer][name]) == pytest.approx(expected, rel=0.01), (layer, name)
