"""Coupler angles from the track geometry, docs/method.md section 5, eqs. (6)-(12).

The bogie pivots sit on the track centre-line and the coupler has a fixed
length: the angle between a coupler and the carbodies it joins then depends on
the local curvature only (Dollevoet et al., "Fast Estimation of the Derailment
Risk of a Braking Train in Curves and Turnouts", IAVSD 2011, section on the
coupler angle). All angles are small; lengths are measured along the track.

Conventions
-----------
Track
    ``s`` is the arc length of the track centre-line, m. The curvature
    ``k(s)`` in 1/m is signed: ``k > 0`` turns to the *left* (heading
    increases anticlockwise seen from above), with the lateral axis ``y``
    positive to the left.
Train
    Vehicle 0 leads; the train runs towards *increasing* ``s``. The train
    position ``s_front`` is the arc length of the **front bogie pivot of
    vehicle 0**. Coupler ``j`` joins the rear end of vehicle ``j`` ("ahead")
    to the front end of vehicle ``j + 1`` ("behind").
Angles (rad)
    ``theta`` (7) is the yaw of vehicle ``j`` relative to vehicle ``j + 1``,
    ``psi_j - psi_{j+1}``. ``phi_ahead`` is the angle of the coupler to
    vehicle ``j``, ``psi_j - psi_c``; ``phi_behind`` the angle of vehicle
    ``j + 1`` to the coupler, ``psi_c - psi_{j+1}`` (``psi`` yaw angles,
    anticlockwise positive). So ``phi_ahead + phi_behind = theta``, both are
    positive in a steady left-hand curve, and a coupler carrying a tensile
    force ``N`` pushes each vehicle end sideways by ``N sin(phi)`` (positive
    to the left): a compressed coupler (``N < 0``) pushes the vehicle ends
    to the outside of the curve where ``phi`` has the sign of ``k``.
"""

from dataclasses import dataclass
from typing import Callable, Literal, Sequence

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicHermiteSpline

Curvature = Callable[[np.ndarray], np.ndarray]

#: rad; angles closer than this to the largest one count as equal (rounding)
TIE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class QuasiStaticVehicle:
    """The data of one vehicle that the quasi-static method needs.

    Parameters
    ----------
    mass : float
        Whole vehicle mass ``m`` (carbody, bogies, wheelsets), kg.
    A : float
        Half the distance between the bogie pivots, m.
    B_front, B_rear : float
        Overhang from the front (rear) bogie pivot to the front (rear)
        coupler pivot, m.
    cg_height : float
        Height ``h`` of the centre of gravity above the rail top used for
        the load transfer in eq. (5), m.
    contact_distance : float
        Lateral distance ``l`` between the wheel-rail contact points of a
        wheelset, m (about 1.5 m for standard gauge).
    mass_centre_height : float, optional
        Height of the vehicle's centre of mass above the rail top (its bodies'
        mass-weighted heights), m: the pitch load transfer of the quasi-static
        wheel unloading; 0 leaves the pitch transfer of the inertia out.
    coupler_height_front, coupler_height_rear : float, optional
        Height of the coupler line at each end above the rail top, m (the
        pitch and roll moments of the coupler forces); 0 leaves them out.
    """

    mass: float
    A: float
    B_front: float
    B_rear: float
    cg_height: float
    contact_distance: float
    mass_centre_height: float = 0.0
    coupler_height_front: float = 0.0
    coupler_height_rear: float = 0.0

    def __post_init__(self):
        for name in ("mass", "A", "contact_distance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("B_front", "B_rear", "cg_height"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class CouplerAngles:
    """Eqs. (7)-(12) for every coupler at every train position.

    Arrays have shape ``(n_positions, n_couplers)`` except ``s_front``
    (``(n_positions,)``); angles in rad, see the module doc for signs.

    Attributes
    ----------
    s_front : ndarray
        Train positions: arc length of the front bogie pivot of vehicle 0, m.
    alpha, beta : ndarray
        Eqs. (8), (9): yaw of vehicle ``j`` relative to the track tangent at
        its rear pivot, and of the track tangent at the front pivot of
        vehicle ``j + 1`` relative to that vehicle.
    gamma : ndarray
        Eq. (10): half the change of track heading between the two pivots
        next to the coupler.
    theta : ndarray
        Eq. (7): yaw of vehicle ``j`` relative to vehicle ``j + 1``.
    phi_ahead, phi_behind : ndarray
        Eq. (12): coupler angle to vehicle ``j`` and to vehicle ``j + 1``.
    method : str
        ``"study"`` or ``"exact"``, see :func:`coupler_angles`.
    """

    s_front: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    theta: np.ndarray
    phi_ahead: np.ndarray
    phi_behind: np.ndarray
    method: str


def coupler_spans(vehicles: Sequence[QuasiStaticVehicle], coupler_lengths: Sequence[float]) -> np.ndarray:
    """Distance between the bogie pivots next to each coupler, eq. (6).

    ``L_j = B_rear,j + D_j + B_front,j+1``.

    Parameters
    ----------
    vehicles : sequence of QuasiStaticVehicle
        The train, leading vehicle first.
    coupler_lengths : sequence of float
        Distance ``D_j`` between the two pivots of coupler ``j``, m;
        ``len(vehicles) - 1`` values.

    Returns
    -------
    ndarray, shape (n_couplers,)
        ``L_j``, m.
    """
    D = np.asarray(coupler_lengths, dtype=float)
    if len(vehicles) < 2 or D.shape != (len(vehicles) - 1,):
        raise ValueError(
            f"need at least 2 vehicles and one coupler length per pair, got "
            f"{len(vehicles)} vehicles and {D.size} coupler lengths"
        )
    if np.any(D <= 0):
        raise ValueError(f"coupler lengths must be > 0, got {D.tolist()}")
    B_rear = np.array([v.B_rear for v in vehicles[:-1]])
    B_front = np.array([v.B_front for v in vehicles[1:]])
    return B_rear + D + B_front


def pivot_positions(
    vehicles: Sequence[QuasiStaticVehicle], coupler_lengths: Sequence[float], s_front
) -> tuple[np.ndarray, np.ndarray]:
    """Arc lengths of all bogie pivots for given train positions.

    Parameters
    ----------
    vehicles, coupler_lengths
        See :func:`coupler_spans`.
    s_front : array_like, shape (n_positions,)
        Arc length of the front bogie pivot of vehicle 0, m (train runs
        towards increasing ``s``).

    Returns
    -------
    front, rear : ndarray, shape (n_positions, n_vehicles)
        Arc lengths of the front and rear bogie pivot of each vehicle, m.
    """
    s_front = np.atleast_1d(np.asarray(s_front, dtype=float))
    two_A = 2.0 * np.array([v.A for v in vehicles])
    span = coupler_spans(vehicles, coupler_lengths)
    # offset of each vehicle's front pivot behind the train's front pivot
    offset = np.concatenate([[0.0], np.cumsum(two_A[:-1] + span)])
    front = s_front[:, None] - offset[None, :]
    return front, front - two_A[None, :]


class CurvatureIntegrals:
    """Cumulative integrals of the track curvature on a fine grid.

    With ``k`` sampled on a grid of step ``ds`` and taken piecewise linear
    between the nodes (exact for tangents, circular arcs and clothoids, to
    within one cell at a curvature jump), the track heading
    ``psi(s) = int k ds`` and the lateral offset ``y(s) = int psi ds``
    (small angles, in the frame of the grid start) are integrated exactly
    and interpolated with cubic Hermite splines (exact too: ``psi`` is
    quadratic and ``y`` cubic within a cell). The double integrals (8) and
    (9) are differences of ``y`` and ``psi`` at the pivots.

    Parameters
    ----------
    curvature : callable
        Vectorised ``k(s)``, 1/m, signed (see module doc).
    s_min, s_max : float
        Arc-length range to cover, m.
    ds : float, optional
        Grid step, m. The error at a curvature jump is at most about
        ``ds * |jump| / 2`` in heading.
    """

    def __init__(self, curvature: Curvature, s_min: float, s_max: float, ds: float = 0.01):
        if not ds > 0 or not s_max > s_min:
            raise ValueError(f"need ds > 0 and s_max > s_min, got ds={ds}, [{s_min}, {s_max}]")
        n = int(np.ceil((s_max - s_min) / ds)) + 1
        s = np.linspace(s_min, s_max, max(n, 2))
        k = np.broadcast_to(np.asarray(curvature(s), dtype=float), s.shape)
        if not np.all(np.isfinite(k)):
            raise ValueError("curvature(s) returned non-finite values")
        h = np.diff(s)
        psi = cumulative_trapezoid(k, s, initial=0.0)
        # exact integral of the quadratic psi over each cell (k linear in the cell)
        dy = h * psi[:-1] + h**2 * (2.0 * k[:-1] + k[1:]) / 6.0
        y = np.concatenate([[0.0], np.cumsum(dy)])
        self.s, self.k = s, k
        self.heading = CubicHermiteSpline(s, psi, k, extrapolate=False)
        self.offset = CubicHermiteSpline(s, y, psi, extrapolate=False)


def coupler_angles(
    vehicles: Sequence[QuasiStaticVehicle],
    coupler_lengths: Sequence[float],
    curvature: Curvature,
    s_front,
    ds: float = 0.01,
    method: Literal["study", "exact"] = "study",
) -> CouplerAngles:
    """Coupler angles, eqs. (7)-(12), at every given train position.

    (8)-(10) are integrated numerically over the local curvature
    (:class:`CurvatureIntegrals`), for any alignment and vehicles of
    different geometry:

    .. math::

        \\alpha &= \\frac{1}{2A_j}\\int_{r_j}^{f_j}\\int_{r_j}^{s} k\\,ds\\,ds
                 = \\frac{y(f_j) - y(r_j)}{2A_j} - \\psi(r_j) \\\\
        \\beta  &= \\frac{1}{2A_{j+1}}\\int_{f_{j+1}}^{r_{j+1}}\\int_{f_{j+1}}^{s} k\\,ds\\,ds
                 = \\psi(f_{j+1}) - \\frac{y(f_{j+1}) - y(r_{j+1})}{2A_{j+1}} \\\\
        \\gamma &= \\tfrac12\\int_{f_{j+1}}^{r_j} k\\,ds, \\qquad
        \\theta = \\alpha + \\beta + 2\\gamma \\\\
        \\varphi_j &= (L(\\gamma_a + \\alpha) - B_{j+1}\\theta)/D, \\qquad
        \\varphi_{j+1} = (L(\\gamma_b + \\beta) - B_j\\theta)/D

    With ``method="study"`` ``gamma_a = gamma_b = gamma``: eq. (12) as in the
    study, exact when the curvature is constant between the pivots ``r_j``
    and ``f_{j+1}`` next to the coupler (it takes the track heading there as
    linear). With ``method="exact"`` the gap curvature is weighted by its
    distance from the far pivot, ``gamma_a = (1/L) int k (s - f_{j+1}) ds``
    and ``gamma_b = (1/L) int k (r_j - s) ds`` (their sum is ``2 gamma``),
    which makes (12) exact to first order in the angles for any curvature;
    it differs from the study where a curvature change lies between the two
    pivots, e.g. at a turnout's curve start (see docs/method.md section 5).

    Parameters
    ----------
    vehicles : sequence of QuasiStaticVehicle
        The train, leading vehicle first (only ``A``, ``B_front``,
        ``B_rear`` are used).
    coupler_lengths : sequence of float
        Pivot distance ``D_j`` of each coupler, m.
    curvature : callable
        Vectorised ``k(s)``, 1/m, signed, left-hand positive.
    s_front : array_like
        Train positions: arc length of the front bogie pivot of vehicle 0, m.
    ds : float, optional
        Integration grid step, m.
    method : {"study", "exact"}, optional
        Treatment of the curvature between the pivots next to a coupler.

    Returns
    -------
    CouplerAngles

    References
    ----------
    Dollevoet et al., "Fast Estimation of the Derailment Risk of a Braking
    Train in Curves and Turnouts", IAVSD 2011; docs/method.md section 5.
    """
    if method not in ("study", "exact"):
        raise ValueError(f"method must be 'study' or 'exact', got {method!r}")
    s_front = np.atleast_1d(np.asarray(s_front, dtype=float))
    front, rear = pivot_positions(vehicles, coupler_lengths, s_front)
    track = CurvatureIntegrals(curvature, rear.min() - ds, front.max() + ds, ds)
    psi_f, psi_r = track.heading(front), track.heading(rear)
    y_f, y_r = track.offset(front), track.offset(rear)
    two_A = 2.0 * np.array([v.A for v in vehicles])
    yaw = (y_f - y_r) / two_A  # vehicle yaw angles (chord of the pivots)

    alpha = yaw[:, :-1] - psi_r[:, :-1]  # eq. (8)
    beta = psi_f[:, 1:] - yaw[:, 1:]  # eq. (9)
    gamma = 0.5 * (psi_r[:, :-1] - psi_f[:, 1:])  # eq. (10)
    theta = alpha + beta + 2.0 * gamma  # eq. (7)

    L = coupler_spans(vehicles, coupler_lengths)
    D = np.asarray(coupler_lengths, dtype=float)
    B_ahead = np.array([v.B_rear for v in vehicles[:-1]])
    B_behind = np.array([v.B_front for v in vehicles[1:]])
    if method == "study":
        gamma_a = gamma_b = gamma
    else:
        chord = (y_r[:, :-1] - y_f[:, 1:]) / L  # mean track heading over the gap
        gamma_a = psi_r[:, :-1] - chord
        gamma_b = chord - psi_f[:, 1:]
    phi_ahead = (L * (gamma_a + alpha) - B_behind * theta) / D  # eq. (12)
    phi_behind = (L * (gamma_b + beta) - B_ahead * theta) / D
    return CouplerAngles(s_front, alpha, beta, gamma, theta, phi_ahead, phi_behind, method)


@dataclass(frozen=True)
class GoverningAngle:
    """The largest ``|phi|`` over all couplers, both ends and all positions."""

    phi: float  # rad, signed
    coupler: int  # 0 = between vehicles 0 and 1
    end: Literal["ahead", "behind"]  # the vehicle the angle is measured to
    s_front: float  # train position where it occurs, m


def governing_coupler_angle(angles: CouplerAngles) -> GoverningAngle:
    """The governing (largest absolute) coupler angle and where it occurs.

    Parameters
    ----------
    angles : CouplerAngles
        Result of :func:`coupler_angles`.

    Returns
    -------
    GoverningAngle
        Ties (within ``TIE_TOLERANCE``, rad: identical couplers differ by
        rounding only) go to the first coupler, then the first position,
        then the ``"ahead"`` end.
    """
    both = np.stack([angles.phi_ahead.T, angles.phi_behind.T], axis=-1)  # (coupler, pos, end)
    magnitude = np.abs(both).ravel()
    first = np.flatnonzero(magnitude >= magnitude.max() - TIE_TOLERANCE)[0]
    i_coupler, i_pos, i_end = np.unravel_index(first, both.shape)
    return GoverningAngle(
        phi=float(both[i_coupler, i_pos, i_end]),
        coupler=int(i_coupler),
        end=("ahead", "behind")[i_end],
        s_front=float(angles.s_front[i_pos]),
    )
