"""Wheelset evaluator, run-time contact law and the `railmodel contact` command."""

import argparse
import json

import numpy as np
import pytest

from railmodel.bench import benchmark_states, train_contact_numpy
from railmodel.cli import contact as contact_cli
from railmodel.contact.fastsim import fastsim
from railmodel.contact.geometry import WheelRailPair
from railmodel.contact.hertz import hertz_ellipse_from_load
from railmodel.contact.tables import FIELD, build_contact_table, interpolate_table
from railmodel.contact.wheelset import (
    FASTSIM_GRID, N_PATCH_FIELDS, PF, ContactMaterial, contact_law, evaluate_wheelset, law_params,
    train_contact_nb, wheelset_orientation,
)
from railmodel.errors import RailmodelError
from railmodel.profiles import load_profile

R0 = 0.46
LOAD = 1e4


pytestmark = pytest.mark.usefixtures("temporary_table_cache")


@pytest.fixture(scope="module")
def pair():
    return WheelRailPair(load_profile("S1002"), load_profile("60E1"))


@pytest.fixture(scope="module")
def table(pair):
    return build_contact_table(pair, shift_max=0.008, E_star=ContactMaterial().contact_modulus)


def _vertical_force(wheel):
    return wheel["force"][2]


@pytest.mark.parametrize("shift, yaw, n_left", [(0.0, 0.0, 1), (0.006, 0.0144, 1), (0.0051, 0.0, 2)])
def test_each_wheel_carries_the_requested_load(pair, shift, yaw, n_left):
    """Vertical force of the rail on each wheel (normal and creep forces of all its
    patches) = the requested wheel load (the evaluator's defining condition,
    issue 3 item 5), rel. 1e-8; the second case is the brief's example, the
    third a two-point contact (tread 7 deg + flange root 18 deg) of the left wheel."""
    material = ContactMaterial()
    res = evaluate_wheelset(pair, material, shift, yaw, speed=2.0, load=LOAD)
    assert len(res["left"]["patches"]) == n_left
    for side in ("left", "right"):
        assert _vertical_force(res[side]) == pytest.approx(LOAD, rel=1e-8)


def test_patch_is_the_hertz_ellipse_of_its_load(pair):
    """One patch of the centred wheelset: semi-axes and peak pressure are Hertz's
    for its normal force and curvatures (Johnson 1985, eqs. 4.39-4.41, via
    railmodel.contact.hertz), rel. 1e-6, and p0 = 3 N / (2 pi a b)."""
    from railmodel.contact.geometry import place_pair, wheelset_contact

    material = ContactMaterial()
    res = evaluate_wheelset(pair, material, 0.0, 0.0, speed=2.0, load=LOAD)
    (p,) = res["left"]["patches"]
    (zone,) = wheelset_contact(place_pair(pair), 0.0)["left"]
    a, b, _, p0 = hertz_ellipse_from_load(zone["curvature_long"], zone["curvature_lat"],
                                          material.contact_modulus, p["normal_force"])
    assert p["semi_axis_long"] == pytest.approx(float(a), rel=1e-6)
    assert p["semi_axis_lat"] == pytest.approx(float(b), rel=1e-6)
    assert p["max_pressure"] == pytest.approx(float(p0), rel=1e-6)
    assert p["max_pressure"] == pytest.approx(
        1.5 * p["normal_force"] / (np.pi * p["semi_axis_long"] * p["semi_axis_lat"]), rel=1e-12)
    # a steel wheel of 0.46 m on a 60E1 head under 10 kN: p0 of several hundred MPa
    assert 3e8 < p["max_pressure"] < 1.5e9


def test_creepages_from_wheelset_kinematics(pair):
    """Creepages of the rigid wheelset (Garg & Dukkipati 1984, sec. 5.3; Wickens 2003):

    - tread, no yaw, spin V/r0: xi = 1 - (r - delta_v/2)/r0 with the contact
      point midway in the vertical overlap delta_v (rel. 1e-3), eta = 0, spin
      -+cos(yaw) sin(gamma - roll)/r0 on the left/right wheel (rel. 1e-9);
    - flange with yaw psi: eta = -psi / cos(gamma) (the contact-point lead of
      the yawed wheel adds the vertical slip), within 3 %.
    """
    material = ContactMaterial()
    res = evaluate_wheelset(pair, material, 0.003, 0.0, speed=2.0, load=LOAD)
    for sg, side in ((1, "left"), (-1, "right")):
        (p,) = res[side]["patches"]
        assert p["creepage_lat"] == pytest.approx(0.0, abs=1e-12)
        spin = -sg * np.sin(p["contact_angle"] - sg * res["roll"]) / R0
        assert p["spin"] == pytest.approx(spin, rel=1e-9)
    from railmodel.contact.geometry import place_pair, wheelset_contact

    (zone,) = [z for z in wheelset_contact(place_pair(pair), 0.003)["left"] if z["gap"] < 1e-7]
    p = res["left"]["patches"][0]
    overlap = p["penetration"] / np.cos(p["contact_angle"])
    xi = 1 - (zone["rolling_radius"] - overlap / 2) / R0
    assert p["creepage_long"] == pytest.approx(xi, rel=1e-3)
    psi = 0.01
    res = evaluate_wheelset(pair, material, 0.007, psi, speed=2.0, load=LOAD)
    (p,) = res["left"]["patches"]
    assert p["contact_angle"] > np.radians(55)
    assert p["creepage_lat"] == pytest.approx(-psi / np.cos(p["contact_angle"]), rel=3e-2)


def test_creep_forces_saturate_at_friction_limit(pair):
    """A strongly yawed wheelset (30 mrad) slides: |F_tangential| = mu N on every
    patch (Coulomb bound) within the 10 x 10 FASTSIM discretisation of the
    parabolic traction bound (its discrete integral exceeds N by up to 2 %):
    between 0.9 and 1.02 mu N."""
    material = ContactMaterial(friction=0.3)
    res = evaluate_wheelset(pair, material, 0.002, 0.03, speed=5.0, load=LOAD)
    for side in ("left", "right"):
        for p in res[side]["patches"]:
            ft = np.hypot(p["creep_force_long"], p["creep_force_lat"])
            assert ft <= 0.3 * p["normal_force"] * 1.02
            assert ft > 0.9 * 0.3 * p["normal_force"]


def test_fastsim_production_grid():
    """Production grid 10 x 10: Fy/(mu N) of the reference case (a = 8 mm, b = 4 mm,
    N = 82 kN, G = 82 GPa, nu = 0.28, mu = 0.3, eta = -6.25e-4, spin 0.625 1/m;
    Vollebregt & Wilders 2011) within 0.02 of the 40 x 40 value (issue 3, item 6)."""
    case = dict(a=8e-3, b=4e-3, N=82e3, xi=0.0, eta=-6.25e-4, phi=0.625, G=82e9, nu=0.28, mu=0.3)
    fine = fastsim(**case, nx=40, ny=40)[1] / (0.3 * 82e3)
    prod = fastsim(**case, nx=FASTSIM_GRID[0], ny=FASTSIM_GRID[1])[1] / (0.3 * 82e3)
    assert float(prod) == pytest.approx(float(fine), abs=0.02)


def _rigid_state(table, res, shift):
    """Axle height and roll of a rigid wheelset reproducing the evaluator's per-wheel approaches.

    With c = a - r tan(gamma) of each wheel's touching zone, the law's gap change
    is dh + c (+-d_roll); solve left and right for dh and d_roll.
    """
    _, _, z = interpolate_table(table, [shift])
    c = []
    for side, sg in ((0, 1.0), (1, -1.0)):
        zf = z[0, side, np.argmin(z[0, side, :, FIELD["gap"]])]
        arm = zf[FIELD["y_contact"]] - sg * shift
        c.append(arm - zf[FIELD["rolling_radius"]] * np.tan(zf[FIELD["contact_angle"]]))
    apl, apr = res["left"]["approach"], res["right"]["approach"]
    droll = (apr - apl) / (c[0] + c[1])
    return res["height"] - apl - c[0] * droll, res["roll"] + droll


@pytest.mark.parametrize("shift, yaw, rel", [(0.0, 0.0, 1e-3), (0.003, 0.0, 1e-3), (0.007, 0.0, 1e-3),
                                             (0.007, 0.005, 1e-2)])
def test_contact_law_from_table_equals_direct_evaluation(pair, table, shift, yaw, rel):
    """Run-time law (table interpolation, multi-Hertzian gaps, yaw correction) =
    evaluator on the exact geometry, same rigid state and kinematics.

    Reference: :func:`evaluate_wheelset` (exact, yawed silhouette). Tolerance on
    normal forces and on the resultant: 0.1 % without yaw (table at a grid
    point), 1 % at 5 mrad yaw in flange contact (second-order yaw terms of
    the run-time law; about 2 % at 10 mrad).
    """
    material = ContactMaterial(damping=0.0)
    res = evaluate_wheelset(pair, material, shift, yaw, speed=5.0, load=LOAD)
    height, roll = _rigid_state(table, res, shift)
    A = wheelset_orientation(yaw, roll)
    v, w = np.array([5.0, 0.0, 0.0]), 5.0 / R0 * A[:, 1]
    force, moment = np.zeros(3), np.zeros(3)
    patches = np.zeros((2, 2, N_PATCH_FIELDS))
    contact_law(law_params(table, material), 0, 0.0, 0.0, 0.0, shift, R0 + height, A, v, w,
                force, moment, patches)
    for side, key in enumerate(("left", "right")):
        expected = sum(p["normal_force"] for p in res[key]["patches"])
        assert patches[side, :, PF["normal_force"]].sum() == pytest.approx(expected, rel=rel)
    total = res["left"]["force"] + res["right"]["force"]
    np.testing.assert_allclose(force, total, rtol=0, atol=rel * np.abs(total).max())


def test_compiled_train_kernel_equals_numpy_version(table):
    """train_contact_nb (all wheelsets, one call) = the plain-numpy version of the
    benchmark (same scheme), 1e-6 N, on states spread over tread and flange contact."""
    material = ContactMaterial()
    s, lat, vert, A, v, w = benchmark_states(table, 32)
    force, moment = np.zeros((32, 3)), np.zeros((32, 3))
    patches = np.zeros((32, 2, 2, N_PATCH_FIELDS))
    train_contact_nb(law_params(table, material), s, lat, vert, A, v, w, force, moment, patches)
    F, M = train_contact_numpy(table, material, s, lat, vert, A, v, w)
    np.testing.assert_allclose(force, F, rtol=0, atol=1e-6)
    np.testing.assert_allclose(moment, M, rtol=0, atol=1e-6)
    flange = patches[..., PF["contact_angle"]] > np.radians(55)
    assert (flange & (patches[..., PF["normal_force"]] > 0)).any()  # the spread reaches the flange


def test_strips_apply_from_their_track_position(table):
    """ContactMaterial(normal_contact="kik_piotrowski", strips_from=s1): before s1 the law is the Hertz
    ellipses' to the bit, from s1 on the strips' (the plain rails before a switch, scenario key
    approach_normal_contact). The states reach tread and flange contact, where the two laws differ."""
    n = 32
    _, lat, vert, A, v, w = benchmark_states(table, n)

    def forces(material, s):
        force, moment = np.zeros((n, 3)), np.zeros((n, 3))
        train_contact_nb(law_params(table, material), np.full(n, s), lat, vert, A, v, w, force, moment,
                         np.zeros((n, 2, 2, N_PATCH_FIELDS)))
        return force

    split = ContactMaterial(normal_contact="kik_piotrowski", strips_from=2.0)
    hertz, strips = forces(ContactMaterial(), 0.0), forces(ContactMaterial(normal_contact="kik_piotrowski"), 0.0)
    assert np.abs(hertz - strips).max() > 100.0  # N: the laws differ on these states
    np.testing.assert_array_equal(forces(split, 1.999), hertz)
    np.testing.assert_array_equal(forces(split, 2.0), strips)


def test_mirrored_wheelsets_give_mirrored_forces(table):
    """(y, yaw, roll, v_y, w_z) -> (-y, -yaw, -roll, -v_y, -w_z) mirrors the forces:
    Fx, Fz equal, Fy opposite; left and right patches swap (exact to 1e-9 N)."""
    material = ContactMaterial()
    params = law_params(table, material)
    out = []
    for sg in (1.0, -1.0):
        roll0 = np.interp(sg * 0.0065, table.shift, table.roll[0])
        A = wheelset_orientation(sg * 0.004, roll0)
        v = np.array([10.0, sg * 0.01, 0.0])
        w = 10.0 / R0 * A[:, 1] + np.array([0.0, 0.0, sg * 0.02])
        h0 = np.interp(sg * 0.0065, table.shift, table.height[0])
        f, m, p = np.zeros(3), np.zeros(3), np.zeros((2, 2, N_PATCH_FIELDS))
        contact_law(params, 0, 0.0, 0.0, 0.0, sg * 0.0065, R0 + h0 - 1e-4, A, v, w, f, m, p)
        out.append((f, p))
    (f1, p1), (f2, p2) = out
    np.testing.assert_allclose(f2, f1 * [1, -1, 1], atol=1e-9)
    np.testing.assert_allclose(p2[1, :, PF["normal_force"]], p1[0, :, PF["normal_force"]], atol=1e-9)


def _run_cli(argv, capsys):
    parser = argparse.ArgumentParser()
    contact_cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["contact"] + argv)
    args.func(args)
    return capsys.readouterr().out


def test_cli_contact_json(capsys):
    """The brief's command: JSON keys and units as specified; each wheel presses
    the rail down with exactly its load, Fz = -load (rel. 1e-9), shared between
    the vertical components of the normal forces and of the lateral creep
    forces: sum(N cos(gamma)) = load + sum(Fy sign sin(gamma))."""
    out = _run_cli(["--wheel", "S1002", "--rail", "60E1", "--inclination", "0.025", "--gauge", "1.435",
                    "--flange-back", "1.360", "--wheel-radius", "0.46", "--y", "0.006",
                    "--yaw", "0.0144", "--speed", "2.0", "--load", "10000", "--friction", "0.3",
                    "--json"], capsys)
    data = json.loads(out)
    assert set(data) == {"roll_rad", "left", "right"}
    for side in ("left", "right"):
        w = data[side]
        assert set(w) == {"Fx_N", "Fy_N", "Fz_N", "patches"}
        sg = 1.0 if side == "left" else -1.0
        creep_z = sum(p["Fy_N"] * sg * np.sin(np.radians(p["contact_angle_deg"])) for p in w["patches"])
        assert w["Fz_N"] == pytest.approx(-1e4, rel=1e-9)
        for p in w["patches"]:
            assert set(p) == {"y_rail_mm", "y_wheel_mm", "contact_angle_deg", "normal_force_N", "Fx_N",
                              "Fy_N", "a_mm", "b_mm", "pmax_MPa", "creepages"}
            assert set(p["creepages"]) == {"longitudinal", "lateral", "spin"}
        load = sum(p["normal_force_N"] * np.cos(np.radians(p["contact_angle_deg"])) for p in w["patches"])
        assert load == pytest.approx(1e4 + creep_z, rel=1e-8)
    # shifted left: the left wheel runs nearer its flange than the right one
    assert data["left"]["patches"][-1]["contact_angle_deg"] > data["right"]["patches"][0]["contact_angle_deg"]
    assert data["roll_rad"] > 0


@pytest.mark.parametrize("argv, match", [
    (["--y", "6"], "--y"), (["--load", "-5"], "--load"), (["--gauge", "1435"], "--gauge"),
    (["--rail", "no_such_rail.prr"], "no_such_rail"), (["--wheel", "60E1"], "wheel"),
    (["--y", "nan"], "--y"), (["--yaw", "nan"], "--yaw"), (["--spin", "inf"], "--spin"),
    (["--lateral-speed", "nan"], "--lateral-speed"),
])
def test_cli_contact_bad_options(argv, match, capsys):
    with pytest.raises(RailmodelError, match=match):
        _run_cli(argv, capsys)
