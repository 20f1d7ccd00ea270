"""Kik-Piotrowski strip-wise normal contact (railmodel.contact.kik_piotrowski) against Hertz and in the contact law."""

import math

import numpy as np
import pytest

from railmodel.contact.geometry import STRIP_WIDTH, WheelRailPair
from railmodel.contact.hertz import hertz_constants
from railmodel.contact.kik_piotrowski import VIRTUAL_PENETRATION, displacement_integral, kik_piotrowski_patch
from railmodel.contact.tables import FIELD, build_contact_table, interpolate_table
from railmodel.contact.wheelset import (
    N_PATCH_FIELDS, PF, ContactMaterial, law_params, train_contact_nb, wheelset_orientation,
)
from railmodel.errors import RailmodelError
from railmodel.profiles import load_profile

pytestmark = pytest.mark.usefixtures("temporary_table_cache")

#: contact modulus of steel on steel, E / (2 (1 - nu^2)), E = 210 GPa, nu = 0.28, Pa
E_STAR = 210e9 / (2 * (1 - 0.28**2))
R0 = 0.46


def _paraboloid(delta, R_lat, width, offset=0.0, n=400):
    """Penetration of a paraboloidal gap y^2 / (2 R_lat) pressed by delta, on strips of the given width."""
    y = (np.arange(-n, n + 1) + offset) * width
    return delta - y**2 / (2 * R_lat)


def test_displacement_integral_limits():
    """G(a) = int sqrt(1 - t^2) asinh(a / |t|) dt: odd; G(a) -> 2 a ln(4 / a) for small a (G'(a) = 2 int_0^1
    sqrt(1 - t^2) / sqrt(t^2 + a^2) dt -> 2 (asinh(1 / a) - 1 + ln 2)); G(a) - (pi/2) ln(2 a) -> (pi/2)(ln 2 + 1/2)
    for large a (asinh(u) ~ ln 2u, int sqrt(1 - t^2) ln|t| dt = -(pi/2)(ln 2 + 1/2)); tolerances 0.1 % and 1e-3."""
    assert displacement_integral(-0.3) == pytest.approx(-displacement_integral(0.3), rel=1e-12)
    a = 1e-4
    assert displacement_integral(a) == pytest.approx(2 * a * math.log(4 / a), rel=1e-3)
    a = 1e4
    assert displacement_integral(a) - 0.5 * math.pi * math.log(2 * a) == pytest.approx(
        0.5 * math.pi * (math.log(2) + 0.5), abs=1e-3)


@pytest.mark.parametrize("delta", [20e-6, 50e-6, 100e-6])
def test_equal_curvatures_and_half_penetration_are_hertz(delta):
    """With equal curvatures (a sphere of radius R0 on a plane) and eps = 1/2 the method is Hertz's solution
    (Johnson, Contact Mechanics, 1985, eqs. 4.22-4.23): N = 4/3 E* sqrt(R) delta^1.5, a = sqrt(R delta).
    Tolerance 0.2 % for N and the semi-axis, 1 % for the area, at the shipped strip width (0.5 mm, a patch of
    2a = 6-14 mm)."""
    res = kik_piotrowski_patch(_paraboloid(delta, R0, STRIP_WIDTH), R0, STRIP_WIDTH, E_STAR, eps=0.5)
    a = math.sqrt(R0 * delta)
    assert res["normal_force"] == pytest.approx(4 / 3 * E_STAR * math.sqrt(R0) * delta**1.5, rel=2e-3)
    assert res["x_max"] == pytest.approx(a, rel=2e-3)
    assert res["area"] == pytest.approx(math.pi * a * a, rel=0.01)


@pytest.mark.parametrize("ratio", [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0])
def test_elliptic_hertz_patches_within_the_method_accuracy(ratio):
    """Hertzian gaps of curvature ratio B/A = 0.1-10 (A of the wheel's radius 0.46 m), eps = 0.55 (the
    authors' value): N within 7 % of Hertz's (measured: 0.2-6.3 %; Piotrowski & Kik 2008 choose eps for this
    range of ellipses, their method approximates the patch's shape)."""
    A = 0.5 / R0
    B = ratio * A
    delta = 80e-6
    width = 2.5e-4 if ratio < 5 else 1e-4  # a few dozen strips across the narrow ellipses
    res = kik_piotrowski_patch(_paraboloid(delta, 1 / (2 * B), width, n=800), 1 / (2 * A), width, E_STAR,
                               eps=VIRTUAL_PENETRATION)
    k, _, _ = hertz_constants(np.array([A]), np.array([B]), E_STAR)
    assert res["normal_force"] == pytest.approx(k[0] * delta**1.5, rel=0.07)


def test_force_is_continuous_as_the_patch_crosses_the_strips():
    """A Hertz patch moved across the strips in tenths of a strip: the force stays within 0.2 % (measured
    0.12 %: the virtual penetration follows the deepest strip, up to (w/2)^2 / (2 R) = 0.1 um below the
    vertex, 0.2 % of 50 um)."""
    forces = [kik_piotrowski_patch(_paraboloid(50e-6, 0.3, STRIP_WIDTH, offset=t), R0, STRIP_WIDTH,
                                   E_STAR)["normal_force"] for t in np.linspace(0.0, 1.0, 11)]
    assert np.ptp(forces) < 2e-3 * np.mean(forces)


def test_exchanging_maxima_of_a_conformal_patch_do_not_make_the_force_jump():
    """A wide conformal patch (a worn blade) with two maxima 20 mm apart that exchange: their heights cross by
    +-0.5 um in 201 steps. The force must change by less than 0.05 % per step; one origin at the deepest strip
    jumped by several per cent where the maxima exchanged (the switch's solver failures)."""
    y = np.arange(-120, 121) * STRIP_WIDTH
    base = 40e-6 - y**2 / (2 * 2.0)  # lateral radius 2 m: conformal
    bumps = [np.exp(-((y - c) / 3e-3) ** 2) for c in (-10e-3, 10e-3)]
    forces = np.array([kik_piotrowski_patch(base + (2e-6 + t) * bumps[0] + (2e-6 - t) * bumps[1], R0,
                                            STRIP_WIDTH, E_STAR)["normal_force"] for t in np.linspace(-5e-7, 5e-7, 201)])
    assert np.abs(np.diff(forces)).max() < 5e-4 * forces.mean()


@pytest.fixture(scope="module")
def plain_table():
    return build_contact_table(WheelRailPair(load_profile("S1002"), load_profile("60E1")), shift_max=0.008,
                               E_star=ContactMaterial().contact_modulus)


def test_strip_gaps_touch_where_the_zones_touch(plain_table):
    """The table's strip gaps (fixed wheel strips) meet the rail where its zones do: at every shift the
    smallest strip gap of each wheel is within 10 um of the touching zone's 0 (the strips are 0.5 mm apart on
    the flange root's 14 mm radius, a sagitta of (0.25 mm)^2 / (2 x 14 mm) = 2 um, plus the spline)."""
    gap = plain_table.strip_gap[0].min(axis=-1)  # (ny, side)
    zone_gap = plain_table.zones[0, ..., FIELD["gap"]].min(axis=-1)
    assert np.all(np.abs(gap - zone_gap) < 1e-5)
    assert np.all(zone_gap < 1e-9)


def _press(table, material, shift, approach, spin=10.0 / R0):
    """Force and patches of a wheelset at the table's rigid contact, pressed down by ``approach`` (m), at
    10 m/s, its wheels turning at ``spin`` (rad/s; default rolling)."""
    roll, height, _ = interpolate_table(table, [shift])
    params = law_params(table, material)
    A = wheelset_orientation(np.zeros(1), roll)
    v = np.array([[10.0, 0.0, 0.0]])
    w = spin * A[:, :, 1]
    F, M, P = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 2, 2, N_PATCH_FIELDS))
    train_contact_nb(params, np.zeros(1), np.array([shift]), np.array([R0 + height[0] - approach]), A, v, w, F, M, P)
    return F[0], P[0]


def test_kik_piotrowski_law_carries_the_wheel_loads_like_hertz_on_plain_track(plain_table):
    """S1002 on 60E1 1:40, centred and in flange contact (6.5 mm): the strip-wise law and the Hertz law press
    the wheelset at the same approach. The vertical forces agree within 30 % (the S1002/60E1 tread gap is
    not a paraboloid: it is flatter on the field side than the zone's curvature, measured +27 % for the
    strips, which span a patch 9.5 mm wide against Hertz's 7.8 mm), the lateral force in flange contact
    within 15 % and its contact angle within 2 degrees."""
    hertz, strips = ContactMaterial(), ContactMaterial(normal_contact="kik_piotrowski")
    for shift in (0.0, 0.0065):
        Fh, Ph = _press(plain_table, hertz, shift, 60e-6)
        Fk, Pk = _press(plain_table, strips, shift, 60e-6)
        assert Fk[2] == pytest.approx(Fh[2], rel=0.3)
    assert Fk[1] == pytest.approx(Fh[1], rel=0.15)
    loaded = Ph[0, :, PF["normal_force"]].argmax()
    assert Pk[0, loaded, PF["normal_force"]] > 0
    assert math.degrees(abs(Pk[0, loaded, PF["contact_angle"]] - Ph[0, loaded, PF["contact_angle"]])) < 2


def test_kik_piotrowski_creep_force_saturates_at_friction(plain_table):
    """A locked wheelset sliding at 10 m/s: every loaded patch's creep force is mu N (FASTSIM's full
    sliding), tolerance 1 %."""
    _, P = _press(plain_table, ContactMaterial(normal_contact="kik_piotrowski", friction=0.3), 0.0, 60e-6, spin=0.0)
    N = P[..., PF["normal_force"]]
    T = np.hypot(P[..., PF["creep_force_long"]], P[..., PF["creep_force_lat"]])
    assert N.max() > 1e4
    np.testing.assert_allclose(T[N > 0], 0.3 * N[N > 0], rtol=0.01)


def test_unknown_normal_contact_is_refused():
    with pytest.raises(RailmodelError, match="normal_contact"):
        ContactMaterial(normal_contact="winkler")
    with pytest.raises(RailmodelError, match="virtual_penetration"):
        ContactMaterial(normal_contact="kik_piotrowski", virtual_penetration=1.5)
