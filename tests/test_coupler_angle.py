"""Coupler angles, eqs. (6)-(12) (railmodel.coupler_angle).

References: docs/method.md sections 5 and 6 (figures of Dollevoet et al., IAVSD
2011), the closed form (11) for piecewise-constant curvature, and an
independent exact-geometry reference (bogie pivots placed exactly on the
centre-line of a circle / straight-then-circle turnout, chords and
atan2, no small-angle approximation) written below.
"""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import fresnel

from railmodel.coupler_angle import (
    CurvatureIntegrals,
    QuasiStaticVehicle,
    coupler_angles,
    coupler_spans,
    governing_coupler_angle,
    pivot_positions,
)

R = 260.0  # m, docs/method.md section 3
# docs/method.md section 6: A = 9.5 m, B = 2.405 m, D = 1.148 m (L_v = 24.958 m)
A, B, D = 9.5, 2.405, 1.148
LOCO = QuasiStaticVehicle(mass=88000.0, A=A, B_front=B, B_rear=B, cg_height=2.16, contact_distance=1.5)
WAGON = QuasiStaticVehicle(mass=80000.0, A=A, B_front=B, B_rear=B, cg_height=2.16, contact_distance=1.5)
TRAIN = [LOCO] + [WAGON] * 7
COUPLERS = [D] * 7
L = 2 * B + D  # eq. (6)
L_V = 2 * A + 2 * B + D  # vehicle length L_v of docs/method.md section 5


def turnout(s):
    """1:9 turnout diverging route: straight, then R = 260 m from s = 0 (left-hand)."""
    return np.where(np.asarray(s) >= 0.0, 1.0 / R, 0.0)


# --- exact-geometry reference ---------------------------------------------------


def centre_line(s, s0, radius, lt=0.0):
    """Exact point of a straight (s < s0), a left-hand clothoid of length `lt`
    (heading (s - s0)^2 / (2 radius lt), Fresnel integrals) and an arc of `radius`."""
    u = s - s0
    if u < 0:
        return np.array([s, 0.0])
    scale = np.sqrt(np.pi * radius * lt)
    if u < lt:
        fs, fc = fresnel(u / scale)
        return np.array([s0 + scale * fc, scale * fs])
    fs, fc = fresnel(lt / scale) if lt > 0 else (0.0, 0.0)
    p1, psi1 = np.array([s0 + scale * fc, scale * fs]), lt / (2 * radius)
    a = psi1 + (u - lt) / radius
    return p1 + radius * np.array([np.sin(a) - np.sin(psi1), np.cos(psi1) - np.cos(a)])


def direct_coupler_angles(vehicles, lengths, s_front, s0, radius, lt=0.0):
    """Angles by placing pivots exactly on the centre-line (no small angles).

    Each vehicle's rear pivot is the centre-line point at chord 2A behind its
    front pivot; a coupler pivot lies at distance B beyond the bogie pivot on
    the carbody axis; the next vehicle's front pivot is found so that the two
    coupler pivots are exactly D apart. Returns (phi_ahead, phi_behind) per
    coupler with the module's signs: psi_j - psi_c and psi_c - psi_{j+1}.
    """

    def place(s_f, v):
        p_f = centre_line(s_f, s0, radius, lt)
        s_r = brentq(lambda s: np.hypot(*(centre_line(s, s0, radius, lt) - p_f)) - 2 * v.A,
                     s_f - 2.2 * v.A, s_f - 2 * v.A + 1e-12, xtol=1e-13)
        p_r = centre_line(s_r, s0, radius, lt)
        e = (p_f - p_r) / (2 * v.A)
        return p_f, p_r, e, s_r

    ahead, behind = [], []
    p_f, p_r, e, s_r = place(s_front, vehicles[0])
    for v_a, v_b, d in zip(vehicles[:-1], vehicles[1:], lengths):
        c_a = p_r - v_a.B_rear * e

        def gap(s_f):
            q_f, _, e_b, _ = place(s_f, v_b)
            return np.hypot(*(c_a - (q_f + v_b.B_front * e_b))) - d

        span = v_a.B_rear + d + v_b.B_front
        s_fb = brentq(gap, s_r - span - 0.5, s_r - span + 0.5, xtol=1e-13)
        q_f, q_r, e_b, s_rb = place(s_fb, v_b)
        c = c_a - (q_f + v_b.B_front * e_b)
        yaw_a, yaw_c, yaw_b = (np.arctan2(u[1], u[0]) for u in (e, c, e_b))
        ahead.append(yaw_a - yaw_c)
        behind.append(yaw_c - yaw_b)
        p_r, e, s_r = q_r, e_b, s_rb
    return np.array(ahead), np.array(behind)


# --- tests --------------------------------------------------------------------------


def test_spans_and_pivots_follow_eq6():
    """Eq. (6) L = B_i + B_i+1 + D with different front/rear overhangs; pivot spacing."""
    v1 = QuasiStaticVehicle(1.0, 9.0, 2.0, 3.0, 1.0, 1.5)
    v2 = QuasiStaticVehicle(1.0, 8.0, 2.5, 1.0, 1.0, 1.5)
    assert coupler_spans([v1, v2], [1.2]) == pytest.approx([3.0 + 1.2 + 2.5], abs=1e-12)
    front, rear = pivot_positions([v1, v2], [1.2], [100.0])
    assert front[0] == pytest.approx([100.0, 100.0 - 18.0 - 6.7], abs=1e-12)
    assert rear[0] == pytest.approx([82.0, 100.0 - 18.0 - 6.7 - 16.0], abs=1e-12)


def test_cumulative_integrals_exact_for_clothoid():
    """Heading and offset of a clothoid k = c s: psi = c s^2/2, y = c s^3/6 (analytic), to 1e-12."""
    c = 1.0 / (260.0 * 60.0)
    track = CurvatureIntegrals(lambda s: c * s, 0.0, 60.0, ds=0.7)
    s = np.array([3.3, 17.0, 59.9])
    assert track.heading(s) == pytest.approx(c * s**2 / 2, rel=1e-12)
    assert track.offset(s) == pytest.approx(c * s**3 / 6, rel=1e-12)


def test_steady_curve_angle():
    """docs/method.md section 6: constant radius, identical vehicles, phi = L_v/(2R) = 2.75 deg (+-0.02)."""
    angles = coupler_angles(TRAIN, COUPLERS, lambda s: np.full_like(s, 1.0 / R), [0.0, 37.0])
    L_v = 2 * A + 2 * B + D
    assert L_v == pytest.approx(24.96, abs=0.005)
    for phi in (angles.phi_ahead, angles.phi_behind):
        assert np.degrees(phi) == pytest.approx(np.full(phi.shape, 2.75), abs=0.02)
        # analytic small-angle value, to the integration accuracy
        assert phi == pytest.approx(np.full(phi.shape, L_v / (2 * R)), rel=1e-9)
    # right-hand curve: same magnitude, opposite sign
    right = coupler_angles(TRAIN, COUPLERS, lambda s: np.full_like(s, -1.0 / R), [0.0])
    assert right.phi_ahead == pytest.approx(-angles.phi_ahead[:1], rel=1e-9)


@pytest.mark.parametrize("s_front", [-5.0, 15.0, 21.0, 24.958, 31.0, 60.0, 150.0])
def test_integrals_equal_closed_form_eq11(s_front):
    """(8)-(10) integrated numerically equal (11) on piecewise-constant curvature.

    Reference: alpha = A k(vehicle j), beta = A k(vehicle j+1), gamma = (1/2)
    int k over the gap, evaluated here from the lengths of each pivot interval
    that lie in the curve (two different vehicles: A 9.5 m / 8 m, B 2.405 / 3 m);
    (11) holds where each vehicle's pivots lie on one radius, which the
    positions chosen ensure for the intervals compared. Tolerance 2e-5 rad
    (curvature jump smeared over one 0.01 m grid cell: ds k / 2).
    """
    v2 = QuasiStaticVehicle(80000.0, 8.0, 3.0, 3.0, 2.0, 1.5)
    train, lengths = [LOCO, v2], [1.3]
    a = coupler_angles(train, lengths, turnout, [s_front])
    (f0, f1), (r0, r1) = (x[0] for x in pivot_positions(train, lengths, [s_front]))
    in_curve = max(0.0, r0 - max(f1, 0.0))  # length of the gap f1..r0 in the curve
    if r0 >= 0 or f0 <= 0:  # vehicle 0 on one radius
        assert a.alpha[0, 0] == pytest.approx(LOCO.A * turnout(r0), abs=2e-5)
    if r1 >= 0 or f1 <= 0:
        assert a.beta[0, 0] == pytest.approx(v2.A * turnout(r1), abs=2e-5)
    assert a.gamma[0, 0] == pytest.approx(in_curve / (2 * R), abs=2e-5)
    assert a.theta[0, 0] == pytest.approx(a.alpha[0, 0] + a.beta[0, 0] + 2 * a.gamma[0, 0], abs=1e-15)


def test_turnout_entry_reference_angles():
    """docs/method.md section 6: turnout entry, 7.14 deg (+-0.03) at the locomotive, -3.73 deg (+-0.05) at the wagon.

    Configuration: locomotive in the curve, the first wagon's front bogie
    pivot just on the straight (at the curve start, s_front = 2A + L), its
    overhang in the curve. Both methods agree there (curvature constant
    over the gap).
    """
    s_ref = 2 * A + L - 1e-3
    for method in ("study", "exact"):
        a = coupler_angles(TRAIN, COUPLERS, turnout, [s_ref], method=method)
        assert np.degrees(a.phi_ahead[0, 0]) == pytest.approx(7.14, abs=0.03)
        assert np.degrees(a.phi_behind[0, 0]) == pytest.approx(-3.73, abs=0.05)


def test_governing_angle_through_turnout():
    """Governing |phi| as the train runs through the turnout.

    Study's (12): the maximum of the locomotive-side angle is the
    turnout-entry configuration, 7.14 deg (+-0.03, docs/method.md section 6) at
    s_front = 2A + L = 24.96 m (+-0.05 m, the position grid). Exact
    geometry (method="exact"): the maximum lies where the curve starts at
    the wagon's front coupler pivot, u = B + D beyond the locomotive's rear
    pivot; analytic first-order value phi = ((u + A)(B + D) - u^2/2)/(R D)
    (derivation in docs/method.md section 6) = 7.69 deg, to 0.005 deg.
    """
    s = np.arange(-5.0, 260.0, 0.05)
    study = coupler_angles(TRAIN, COUPLERS, turnout, s)
    g = governing_coupler_angle(study)
    assert np.degrees(g.phi) == pytest.approx(7.14, abs=0.03)
    first = np.argmax(study.phi_ahead[:, 0])
    assert s[first] == pytest.approx(2 * A + L, abs=0.05)

    exact = coupler_angles(TRAIN, COUPLERS, turnout, s, method="exact")
    g = governing_coupler_angle(exact)
    u = B + D
    phi_ref = ((u + A) * (B + D) - u**2 / 2) / (R * D)
    assert g.phi == pytest.approx(phi_ref, abs=np.radians(0.005))
    assert g.coupler == 0 and g.end == "ahead"
    assert g.s_front == pytest.approx(2 * A + u, abs=0.05)


@pytest.mark.parametrize("s_front", [10.0, 19.5, 22.0, 23.5, 24.9, 27.0, 33.0, 45.0, 80.0])
def test_exact_method_matches_direct_geometry(s_front):
    """method="exact" equals the exact placement of the pivots on the turnout
    centre-line at every position (independent reference, tolerance 0.01 deg:
    third-order small-angle terms, phi^3/6 ~ 0.005 deg at 8 deg); "study" agrees wherever
    the curvature is constant between the pivots next to each coupler."""
    n = 3  # locomotive + 2 wagons, different rear wagon overhang
    train = [LOCO, WAGON, QuasiStaticVehicle(80000.0, 8.0, 3.0, 2.0, 2.0, 1.5)]
    lengths = [D, 1.3]
    ahead, behind = direct_coupler_angles(train, lengths, s_front, 0.0, R)
    exact = coupler_angles(train, lengths, turnout, [s_front], method="exact")
    tol = np.radians(0.01)
    assert exact.phi_ahead[0] == pytest.approx(ahead, abs=tol)
    assert exact.phi_behind[0] == pytest.approx(behind, abs=tol)
    study = coupler_angles(train, lengths, turnout, [s_front], method="study")
    front, rear = pivot_positions(train, lengths, [s_front])
    for j in range(n - 1):
        lo, hi = front[0, j + 1], rear[0, j]
        if not lo < 0.0 < hi:  # gap on one radius
            assert study.phi_ahead[0, j] == pytest.approx(ahead[j], abs=tol)
            assert study.phi_behind[0, j] == pytest.approx(behind[j], abs=tol)


def test_steady_curve_matches_direct_geometry():
    """Whole train on a full circle: exact placement gives 2.75 deg too (0.005 deg)."""
    ahead, behind = direct_coupler_angles(TRAIN, COUPLERS, 300.0, 0.0, R)
    a = coupler_angles(TRAIN, COUPLERS, turnout, [300.0])
    assert a.phi_ahead[0] == pytest.approx(ahead, abs=np.radians(0.005))
    assert a.phi_behind[0] == pytest.approx(behind, abs=np.radians(0.005))


LT = 80.0  # m, clothoid length of the transition tests


def clothoid(s):
    """Straight, clothoid 0 -> 1/R over LT from s = 0, then R = 260 m (left-hand)."""
    return np.clip(np.asarray(s) / LT, 0.0, 1.0) / R


def test_transition_curve_between_straight_and_curve():
    """Transition curve: angles between the straight and the full-curve values.

    Analytic references (first order, identical vehicles; docs/method.md section 5):
    the mean of the two angles at a coupler, theta/2, rises monotonically from
    0 (straight) to L_v/(2R) = 2.75 deg (full curve) at every position; with
    the pair's four pivots inside the clothoid (k = k_m + c (s - m), m the
    coupler centre) phi = k_m L_v / 2 +- c K with
    K = Y (1 + 2B/D) - (L/2)^3 / (3D), Y = ((L/2 + 2A)^3 - (L/2)^3) / (12 A):
    the curvature gradient turns the coupler towards the vehicle ahead.
    The study's (12) takes the heading over the gap as linear and so has
    K - L^3/(12 D) instead. Tolerance 1e-9 rad (exact integration of linear
    curvature).
    """
    s = np.arange(-10.0, 400.0, 0.5)
    full = (2 * A + 2 * B + D) / (2 * R)
    c = 1.0 / (R * LT)
    yaw = ((L / 2 + 2 * A) ** 3 - (L / 2) ** 3) / (12 * A)
    K = yaw * (1 + 2 * B / D) - (L / 2) ** 3 / (3 * D)
    for method, k_gap in (("study", K - L**3 / (12 * D)), ("exact", K)):
        a = coupler_angles(TRAIN, COUPLERS, clothoid, s, method=method)
        mean = a.theta / 2
        assert np.all(mean >= -1e-12) and np.all(mean <= full + 1e-9)
        assert np.all(np.diff(mean, axis=0) >= -1e-12)
        assert mean[0] == pytest.approx(np.zeros(7), abs=1e-12)
        assert mean[-1] == pytest.approx(np.full(7, full), rel=1e-9)
        front, rear = pivot_positions(TRAIN, COUPLERS, s)
        inside = (rear[:, 1] > 0.1) & (front[:, 0] < LT - 0.1)  # coupler 0's pivots in the ramp
        assert inside.sum() > 50
        k_m = clothoid(rear[inside, 0] - L / 2)
        assert a.phi_ahead[inside, 0] == pytest.approx(k_m * L_V / 2 + c * k_gap, abs=1e-9)
        assert a.phi_behind[inside, 0] == pytest.approx(k_m * L_V / 2 - c * k_gap, abs=1e-9)


@pytest.mark.parametrize("s_front", [30.0, 55.0, 90.0, 100.0, 130.0])
def test_transition_matches_direct_geometry(s_front):
    """Clothoid: method="exact" equals exact pivot placement (Fresnel integrals)
    to 0.01 deg (third-order small-angle terms); the governing angle of the
    clothoid run lies between the steady-curve 2.75 deg and the turnout-entry
    7.14 deg (docs/method.md section 6)."""
    train = [LOCO, WAGON, WAGON]
    ahead, behind = direct_coupler_angles(train, [D, D], s_front, 0.0, R, LT)
    exact = coupler_angles(train, [D, D], clothoid, [s_front], method="exact")
    assert exact.phi_ahead[0] == pytest.approx(ahead, abs=np.radians(0.01))
    assert exact.phi_behind[0] == pytest.approx(behind, abs=np.radians(0.01))
    g = governing_coupler_angle(coupler_angles(TRAIN, COUPLERS, clothoid, np.arange(0.0, 300.0, 0.5)))
    assert 2.75 < np.degrees(g.phi) < 7.14


def test_bad_input():
    """Clear errors for inconsistent train data."""
    with pytest.raises(ValueError, match="coupler length"):
        coupler_angles(TRAIN, [D] * 3, turnout, [0.0])
    with pytest.raises(ValueError, match="coupler lengths must be > 0"):
        coupler_spans([LOCO, WAGON], [0.0])
    with pytest.raises(ValueError, match="A must be > 0"):
        QuasiStaticVehicle(1.0, 0.0, 1.0, 1.0, 1.0, 1.5)
    with pytest.raises(ValueError, match="method"):
        coupler_angles(TRAIN, COUPLERS, turnout, [0.0], method="approx")
