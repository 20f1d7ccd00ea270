"""Strip-wise non-Hertzian normal contact: the Kik-Piotrowski method.

A wheel is cut into fixed strips of equal width along its profile
(:func:`railmodel.contact.geometry.wheel_strips`). A contact patch is a run of
neighbouring strips that overlap the rail (normal penetration ``d(y) > 0``,
``y`` the coordinate across the strips along the surface). With ``delta`` the
run's largest penetration, at ``y0``, the method of Kik & Piotrowski [1]_ [2]_:

1. *virtual penetration*: the patch is where the overlap of the undeformed
   surfaces pressed together by ``eps delta`` (``eps`` =
   :data:`VIRTUAL_PENETRATION`) is positive, ``g(y) = d(y) - (1 - eps) delta > 0``;
   its leading edge is ``x_l(y) = sqrt(2 R(y) g(y))``, ``R`` the wheel's
   radius of curvature in the rolling direction (the rail is straight);
2. *pressure*, semi-elliptic along the rolling direction (eq. (13) of [2]_):
   ``p(x, y) = C sqrt(x_l(y)**2 - x**2)``;
3. *normal force*: ``C`` so that the elastic displacement of the two
   half-spaces at the origin ``(0, y0)`` equals ``delta`` (equal materials,
   contact modulus ``E* = E / (2 (1 - nu**2))``)::

       delta = 1 / (pi E*) * integral p / rho dA,   rho = sqrt(x**2 + (y - y0)**2),

   so ``C = pi E* delta / I1`` with ``I1 = integral sqrt(x_l**2 - x**2) / rho dA``,
   and the normal force ``N = C integral (pi / 2) x_l(y)**2 dy``.

Over a strip of width ``w`` and half-length ``x`` the inner integral is
exact: ``integral sqrt(x**2 - s**2) / rho ds dy = x**2 (G(u2 / x) - G(u1 / x))``
with ``u1, u2`` the strip's edges relative to ``y0`` and
``G(a) = integral_{-1}^{1} sqrt(1 - t**2) asinh(a / |t|) dt``
(:func:`displacement_integral`), tabulated once. The origin ``y0`` and
``delta`` are the vertex of the parabola through the deepest strip and its
neighbours, so that they move continuously as the patch moves across the
strips.

For a paraboloidal (Hertzian) gap with equal curvatures and ``eps = 1/2``
the patch, the pressure and the force are Hertz's exactly; ``eps = 0.55`` is
the authors' choice for wheel-rail contact (tested against Hertz,
tests/test_kik_piotrowski.py). A patch is continuous in the wheelset's
motion: a run that appears, or a strip that joins one, starts from zero load.

References
----------
.. [1] W. Kik, J. Piotrowski, "A fast, approximate method to calculate
   normal load at contact between wheel and rail and creep forces during
   rolling", Proc. 2nd Mini Conference on Contact Mechanics and Wear of
   Rail/Wheel Systems, Budapest 1996, 52-61.
.. [2] J. Piotrowski, W. Kik, "A simplified model of wheel/rail contact
   mechanics for non-Hertzian problems and its application in rail vehicle
   dynamic simulations", Vehicle System Dynamics 46 (2008) 27-48.
"""

import functools
import math

import numpy as np
from numba import njit
from scipy.integrate import quad

#: eps, the virtual penetration as a share of the penetration: Piotrowski & Kik 2008 [2] (0.5 is exact
#: for a Hertzian contact of equal curvatures, 0.55 their choice for the elongated wheel-rail patches)
VIRTUAL_PENETRATION = 0.55

#: range and step of the tabulated G(a) in log(a) (:func:`displacement_table`)
_LOG_A = (-14.0, 14.0)
_LOG_STEP = 0.02


def displacement_integral(a):
    """``G(a) = integral_{-1}^{1} sqrt(1 - t**2) asinh(a / |t|) dt``, odd in ``a``, by quadrature.

    ``x**2 (G(u2 / x) - G(u1 / x))`` is the integral of ``sqrt(x**2 - s**2) /
    sqrt(s**2 + y**2)`` over ``|s| < x``, ``u1 < y < u2`` (module docstring).
    """
    if a == 0:
        return 0.0
    value = 2.0 * quad(lambda t: math.sqrt(1.0 - t * t) * math.asinh(abs(a) / t), 0.0, 1.0, limit=200)[0]
    return math.copysign(value, a)


def displacement_table():
    """``G`` tabulated on a uniform grid of ``log(a)``: ``(log_a0, step, values)`` for :func:`displacement_nb`."""
    log_a = np.arange(_LOG_A[0], _LOG_A[1] + 0.5 * _LOG_STEP, _LOG_STEP)
    return float(log_a[0]), _LOG_STEP, np.array([displacement_integral(math.exp(v)) for v in log_a])


@njit(inline="always")
def displacement_nb(a, log_a0, step, values):
    """``G(a)`` from :func:`displacement_table`: linear in ``log(a)``; beyond the table ``G ~ a (2 log(1/a) + ...)``
    (small ``a``, scaled) and ``G ~ (pi / 2) log(a) + const`` (large ``a``)."""
    if a == 0.0:
        return 0.0
    s = 1.0 if a > 0.0 else -1.0
    u = (math.log(abs(a)) - log_a0) / step
    n = values.size
    if u <= 0.0:
        return s * values[0] * abs(a) / math.exp(log_a0)
    if u >= n - 1:
        return s * (values[n - 1] + 0.5 * math.pi * (math.log(abs(a)) - (log_a0 + (n - 1) * step)))
    i = int(u)
    t = u - i
    return s * ((1.0 - t) * values[i] + t * values[i + 1])


#: half-width of the window over which a strip's virtual penetration takes the largest penetration, m:
#: wider than a tread patch (half-width 5-8 mm), so that a Hertzian patch has one virtual penetration
FLOOR_WINDOW = 0.01


@njit(inline="always")
def patch_normal_force_nb(penetration, long_radius, j0, j1, width, eps, E_star, log_a0, step, values,
                          share, half_length):
    """Normal force of one patch, the run of strips ``j0 .. j1 - 1`` (Kik-Piotrowski, module docstring).

    Parameters
    ----------
    penetration : ndarray (n,)
        Normal penetration of every strip of the wheel, m (positive: overlap).
    long_radius : ndarray (n,)
        Radius of curvature of each strip in the rolling direction, m.
    j0, j1 : int
        The run: strips ``j0 <= j < j1`` overlap the rail.
    width : float
        Strip width, m.
    eps : float
        Virtual penetration as a share of the penetration.
    E_star : float
        Contact modulus ``E / (2 (1 - nu**2))``, Pa.
    log_a0, step, values
        :func:`displacement_table`.
    share, half_length : ndarray (n,)
        Written for ``j0 <= j < j1``: each strip's share of the normal force
        (sums to 1, 0 outside the patch) and its half-length ``x_l``, m.

    Returns
    -------
    N : float
        Normal force, N (0 if no strip lies in the virtual patch).
    delta : float
        Largest penetration, m.
    x_max : float
        Largest half-length of the patch, m.
    half_width : float
        Half the width of the strips in the patch, m.
    area : float
        Area of the patch, m^2.

    Notes
    -----
    Two choices keep the force continuous where [2]_'s single origin and
    single virtual penetration would jump, in wide conformal patches whose
    penetration has several nearly equal maxima (a worn switch blade):

    - a strip's virtual penetration is taken from the largest penetration
      within :data:`FLOOR_WINDOW` of it on the wheel, not from the run's
      (it does not change where two runs join);
    - the displacement condition is met on average over all strips of the
      patch, weighted by their share of the load, not at one origin:
      ``C = pi E* sum(s_o d_o) / sum(s_o I1(o))``.

    For a Hertzian patch both are Kik-Piotrowski's method (every point of a
    Hertz patch meets the displacement condition).
    """
    window = int(FLOOR_WINDOW / width)
    delta = 0.0
    for j in range(j0, j1):
        delta = max(delta, penetration[j])
    load = 0.0
    x_max = 0.0
    area = 0.0
    strips = 0
    for j in range(j0, j1):
        top = 0.0
        for i in range(max(0, j - window), min(penetration.size, j + window + 1)):
            top = max(top, penetration[i])
        g = penetration[j] - (1.0 - eps) * top
        share[j] = 0.0
        half_length[j] = 0.0
        if g <= 0.0:
            continue
        x2 = 2.0 * long_radius[j] * g
        half_length[j] = math.sqrt(x2)
        share[j] = x2
        load += x2
        x_max = max(x_max, half_length[j])
        area += 2.0 * half_length[j] * width
        strips += 1
    if strips == 0:
        return 0.0, delta, 0.0, 0.0, 0.0
    # sum over collocation strips o of s_o I1(o), I1(o) = sum_i x_i^2 (G((i - o + 1/2) w / x_i) - G((i - o - 1/2) w / x_i))
    # (G is odd), and sum of s_o d_o
    i1 = 0.0
    target = 0.0
    for i in range(j0, j1):
        x = half_length[i]
        if x == 0.0:
            continue
        target += share[i] * penetration[i]
        lower = displacement_nb(0.5 * width / x, log_a0, step, values)
        acc = 2.0 * lower * share[i]  # o = i
        for m in range(1, max(i - j0, j1 - 1 - i) + 1):
            upper = displacement_nb((m + 0.5) * width / x, log_a0, step, values)
            weight = 0.0
            if i - m >= j0:
                weight += share[i - m]
            if i + m < j1:
                weight += share[i + m]
            acc += (upper - lower) * weight
            lower = upper
        i1 += share[i] * acc
    for j in range(j0, j1):
        share[j] /= load
    # N = C (pi / 2) sum x_l^2 w with C = pi E* sum(s d) / sum(s I1) (the shares s unnormalised in both)
    return math.pi * E_star * target / i1 * 0.5 * math.pi * load * width, delta, x_max, 0.5 * strips * width, area


def kik_piotrowski_patch(penetration, long_radius, width, E_star, eps=VIRTUAL_PENETRATION):
    """Normal force and patch of one run of overlapping strips (array interface of :func:`patch_normal_force_nb`).

    Parameters
    ----------
    penetration : array_like (n,)
        Normal penetration of each strip, m; the patch is the run of positive
        values around the largest.
    long_radius : float or array_like (n,)
        Radius of curvature in the rolling direction, m.
    width : float
        Strip width, m.
    E_star : float
        Contact modulus, Pa.
    eps : float
        Virtual penetration share.

    Returns
    -------
    dict
        ``normal_force`` (N), ``penetration`` (m, at the origin), ``x_max``
        and ``half_width`` (m), ``area`` (m^2), ``share`` (per strip).
    """
    d = np.ascontiguousarray(penetration, dtype=float)
    R = np.ascontiguousarray(np.broadcast_to(np.asarray(long_radius, float), d.shape))
    if d.ndim != 1 or d.max() <= 0:
        raise ValueError("kik_piotrowski_patch: need a 1-D penetration profile with some overlap")
    jp = int(np.argmax(d))
    j0 = jp - int(np.argmin(d[jp::-1] > 0)) + 1 if not (d[: jp + 1] > 0).all() else 0
    j1 = jp + int(np.argmin(d[jp:] > 0)) if not (d[jp:] > 0).all() else d.size
    share, half_length = np.zeros(d.size), np.zeros(d.size)
    N, delta, x_max, half_width, area = patch_normal_force_nb(d, R, j0, j1, float(width), float(eps),
                                                              float(E_star), *kernel_table(), share, half_length)
    return dict(normal_force=N, penetration=delta, x_max=x_max, half_width=half_width, area=area, share=share,
                half_length=half_length)


@functools.cache
def kernel_table():
    """:func:`displacement_table`, computed once per process: the G the compiled contact law takes."""
    return displacement_table()
