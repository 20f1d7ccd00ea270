"""Strip-wise non-Hertzian normal contact: the Kik-Piotrowski method.

A wheel is cut into fixed strips of equal width along its profile
(:func:`railmodel.contact.geometry.wheel_strips`), ``y`` the coordinate
across them along the surface; ``d(y)`` is the normal penetration of the
undeformed surfaces (positive: overlap). For a patch of largest penetration
``delta`` at ``y0``, the method of Kik & Piotrowski [1]_ [2]_:

1. *virtual penetration*: the patch is where the overlap of the undeformed
   surfaces pressed together by ``eps delta`` (``eps`` =
   :data:`VIRTUAL_PENETRATION`) is positive, ``g(y) = d(y) - (1 - eps) delta > 0``;
   its leading edge is ``x_l(y) = sqrt(2 R(y) g(y))``, ``R`` the wheel's
   radius of curvature in the rolling direction (the rail is straight);
2. *pressure*, semi-elliptic along the rolling direction:
   ``p(x, y) = C sqrt(x_l(y)**2 - x**2)``;
3. *normal force*: ``C`` so that the elastic displacement of the two
   half-spaces at the origin ``(0, y0)`` equals ``delta`` (equal materials,
   contact modulus ``E* = E / (2 (1 - nu**2))``)::

       delta = 1 / (pi E*) * integral p / rho dA,   rho = sqrt(x**2 + (y - y0)**2),

   so ``C = pi E* delta / I1`` with ``I1 = integral sqrt(x_l**2 - x**2) / rho dA``,
   and the normal force ``N = C integral (pi / 2) x_l(y)**2 dy``.

Over a strip of width ``w`` and half-length ``x`` the inner integral is
exact: ``integral sqrt(x**2 - s**2) / rho ds dy = x**2 (G(u2 / x) - G(u1 / x))``
with ``u1, u2`` the strip's edges relative to the origin and
``G(a) = integral_{-1}^{1} sqrt(1 - t**2) asinh(a / |t|) dt``
(:func:`displacement_integral`), tabulated once (:func:`kernel_table`).

:func:`strip_pressure_nb` makes the method local (its Notes): each strip's
virtual penetration and pressure scale come from the strips within
:data:`WINDOW` of it, so that the pressure is continuous where the maxima of
a wide conformal patch exchange or two patches join, both of which make the
single origin and penetration of [2]_ jump on a worn switch blade. For a
paraboloidal (Hertzian) gap with equal curvatures and ``eps = 1/2`` the
patch, the pressure and the force are Hertz's exactly; ``eps = 0.55`` is
the authors' choice for wheel-rail contact (tested against Hertz,
tests/test_kik_piotrowski.py). A strip that comes into contact starts from
zero load.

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
from numba import njit, uint64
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


@functools.cache
def displacement_table():
    """``G`` tabulated on a uniform grid of ``log(a)``: ``(log_a0, step, values)`` (for :func:`kernel_table`),
    computed once per process."""
    log_a = np.arange(_LOG_A[0], _LOG_A[1] + 0.5 * _LOG_STEP, _LOG_STEP)
    return float(log_a[0]), _LOG_STEP, np.array([displacement_integral(math.exp(v)) for v in log_a])


#: half-width of the window over which a strip takes its virtual penetration and its share of the
#: displacement condition, m: wider than a tread patch (half-width 5-8 mm), so that a Hertzian patch has one
#: virtual penetration and one pressure scale
WINDOW = 0.01
#: beyond this distance, in half-lengths of the source strip, G takes its two-term asymptote (error of the
#: term below 0.3 %, of the integral below 1e-4)
_FAR = 2.0


@njit(inline="always")
def box_sums_nb(values, lo, hi, length, out):
    """``out[k - lo]``, the sum of ``values[i]`` for ``k - length < i <= k`` and ``lo <= i < hi``, for
    ``lo <= k < hi + length - 1``: a running sum, whose cost does not grow with ``length``."""
    run = 0.0
    for k in range(lo, hi + length - 1):
        if k < hi:
            run += values[k]
        if k - length >= lo:
            run -= values[k - length]
        out[k - lo] = run


@njit(inline="always")
def sliding_max_nb(values, lo, hi, window, queue, out):
    """``out[j]``, the largest of ``values[i]`` for ``|i - j| <= window`` and ``lo <= i < hi``, for ``lo <= j < hi``.

    A monotone queue of indices (``queue``, int work array of ``hi - lo``
    entries or more): each value enters and leaves it once, so that the cost
    does not grow with the window.
    """
    head = 0
    tail = 0
    entering = lo
    for j in range(lo, hi):
        end = min(hi, j + window + 1)
        while entering < end:
            v = values[entering]
            while tail > head and values[queue[tail - 1]] <= v:
                tail -= 1
            queue[tail] = entering
            tail += 1
            entering += 1
        while queue[head] < j - window:
            head += 1
        out[j] = values[queue[head]]


@njit(inline="always")
def strip_pressure_nb(penetration, long_radius, lo, hi, width, eps, E_star, near_table, far,
                      half_length, scale, i1, window_max, queue, box):
    """Kik-Piotrowski pressure on the strips ``lo .. hi - 1`` of a wheel: ``p_j(x) = C_j sqrt(x_j**2 - x**2)``.

    Parameters
    ----------
    penetration : ndarray (n,)
        Normal penetration of every strip of the wheel, m (positive: overlap).
    long_radius : ndarray (n,)
        Radius of curvature of each strip in the rolling direction, m.
    lo, hi : int
        The strips that may touch (outside, no strip overlaps).
    width : float
        Strip width, m.
    eps : float
        Virtual penetration as a share of the penetration.
    E_star : float
        Contact modulus ``E / (2 (1 - nu**2))``, Pa.
    near_table, far
        :func:`kernel_table`.
    half_length, scale, i1 : ndarray (n,)
        Written for ``lo <= j < hi``: the half-length ``x_j`` of each strip's
        part of the patch (m, 0 outside the patch), its pressure scale
        ``C_j`` (Pa/m) and the displacement integral ``I1`` at its centre
        (m^2; also written outside the patch, where it has no meaning).
    window_max : ndarray (n,), queue : int ndarray (n,), box : ndarray (2, n + 2 W + 2)
        Work arrays (:func:`sliding_max_nb`, :func:`box_sums_nb`; ``W`` the
        window in strips, ``int(WINDOW / width)``).

    Returns
    -------
    int
        Number of strips in the patch.

    Notes
    -----
    The method of the module docstring, made local so that the pressure is
    continuous in the penetration wherever the maxima of a wide conformal
    patch (a worn switch blade) exchange, or two patches join:

    - a strip's virtual penetration is ``eps`` times the largest penetration
      within :data:`WINDOW` of it (one value over a Hertzian patch);
    - the displacement condition is met on average over the strips within
      :data:`WINDOW`, weighted by their load and a triangular window:
      ``C_j = pi E* sum_o K_jo s_o d_o / sum_o K_jo s_o I1(o)``, ``s_o = x_o**2``,
      ``K_jo = W + 1 - |o - j|`` (``W`` strips within the window), with
      ``I1(o)`` the displacement integral of all the wheel's strips in the
      patch at strip ``o``'s centre. The triangular window is a box of
      ``W + 1`` strips run twice, so that its cost does not grow with it.

    Every point of a Hertz patch meets the displacement condition, so that
    for a Hertzian gap this is Kik-Piotrowski's method with one pressure scale.
    """
    window = int(WINDOW / width)
    sliding_max_nb(penetration, lo, hi, window, queue, window_max)  # no strip outside lo .. hi - 1 overlaps
    count = 0
    for j in range(lo, hi):
        half_length[j] = 0.0
        scale[j] = 0.0
        i1[j] = 0.0
        if penetration[j] <= 0.0:
            continue
        g = penetration[j] - (1.0 - eps) * window_max[j]
        if g > 0.0:
            half_length[j] = math.sqrt(2.0 * long_radius[j] * g)
            count += 1
    if count == 0:
        return 0
    # I1(o) = sum_i x_i^2 D_i(|o - i|), D_i(m) = G((m + 1/2) w / x_i) - G((m - 1/2) w / x_i) (G is odd), and far from
    # the source its asymptote (G(a) ~ (pi/2)(ln 2a + ln 2 + 1/2) + pi / (32 a^2)); added to every strip between lo
    # and hi (those outside the patch are not used), so that the loops over targets have no branches
    for i in range(lo, hi):
        x = half_length[i]
        if x == 0.0:
            continue
        x2 = x * x
        kappa = x / width
        # D(m) for m < near from the table over (x / w, m), linear in x / w
        near = min(_FAR * kappa + 0.5, near_table.shape[1] - 1.0)
        reach = int(math.ceil(near)) - 1  # the largest m < near
        u = kappa / _KAPPA_STEP
        k = min(int(u), near_table.shape[0] - 2)
        t = u - k
        row0, row1, far0, far1 = near_table[k], near_table[k + 1], far[0], far[1]
        i1[i] += x2 * ((1.0 - t) * row0[0] + t * row1[0])
        # unsigned indices: numba then leaves out its negative-index wraparound, and the loops vectorise
        for m in range(1, min(hi - i, reach + 1)):
            i1[uint64(i + m)] += x2 * ((1.0 - t) * row0[uint64(m)] + t * row1[uint64(m)])
        for m in range(1, min(i - lo, reach) + 1):
            i1[uint64(i - m)] += x2 * ((1.0 - t) * row0[uint64(m)] + t * row1[uint64(m)])
        x2w = x2 / (width * width)
        for m in range(reach + 1, hi - i):
            i1[uint64(i + m)] += x2 * (far0[uint64(m)] + x2w * far1[uint64(m)])
        for m in range(reach + 1, i - lo + 1):
            i1[uint64(i - m)] += x2 * (far0[uint64(m)] + x2w * far1[uint64(m)])
    # sum_o K_jo v_o = sum_{p = 0}^{W} sum_{q = 0}^{W} v_{j + p - q}: two running box sums of W + 1 strips
    for o in range(lo, hi):
        s_o = half_length[o] * half_length[o]
        scale[o] = s_o * penetration[o]
        window_max[o] = s_o * i1[o]
    for values in (scale, window_max):
        box_sums_nb(values, lo, hi, window + 1, box[0])
        box_sums_nb(box[0], 0, hi - lo + window, window + 1, box[1])
        for j in range(lo, hi):
            values[j] = box[1][j - lo + window]
    for j in range(lo, hi):
        scale[j] = math.pi * E_star * scale[j] / window_max[j] if half_length[j] > 0.0 else 0.0
    return count


def pressure_work(strips, width):
    """The work arrays ``window_max, queue, box`` of :func:`strip_pressure_nb` for a wheel of ``strips``
    strips ``width`` wide (m)."""
    window = int(WINDOW / width)
    return np.empty(strips), np.empty(strips, dtype=np.int64), np.empty((2, strips + 2 * window + 2))


def kik_piotrowski_patch(penetration, long_radius, width, E_star, eps=VIRTUAL_PENETRATION):
    """Normal force and patch of a wheel's strips (array interface of :func:`strip_pressure_nb`).

    Parameters
    ----------
    penetration : array_like (n,)
        Normal penetration of each strip, m.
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
        ``normal_force`` (N, ``sum_j C_j (pi / 2) x_j**2 w``), ``x_max`` (m),
        ``half_width`` (m, half the width of the strips in contact), ``area``
        (m^2), and per strip ``half_length`` (m) and ``scale`` (Pa/m).
    """
    d = np.ascontiguousarray(penetration, dtype=float)
    R = np.ascontiguousarray(np.broadcast_to(np.asarray(long_radius, float), d.shape))
    if d.ndim != 1 or d.max() <= 0:
        raise ValueError("kik_piotrowski_patch: need a 1-D penetration profile with some overlap")
    half_length, scale, i1 = np.zeros(d.size), np.zeros(d.size), np.zeros(d.size)
    count = strip_pressure_nb(d, R, 0, d.size, float(width), float(eps), float(E_star), *kernel_table(d.size),
                              half_length, scale, i1, *pressure_work(d.size, width))
    return dict(normal_force=float(np.sum(scale * 0.5 * np.pi * half_length**2 * width)),
                x_max=float(half_length.max()), half_width=0.5 * count * width,
                area=float(np.sum(2 * half_length * width)), half_length=half_length, scale=scale)


#: the near-field table covers strips of half-length up to this many strip widths (50 mm at 0.5 mm), on this
#: step of x / w; a longer strip extrapolates it linearly
_KAPPA_MAX = 100.0
_KAPPA_STEP = 0.05


@functools.cache
def kernel_table(strips):
    """What the compiled kernel takes, computed once per process: ``near_table, far``.

    ``D(m) = G((m + 1/2) w / x) - G((m - 1/2) w / x)`` (``m >= 1``) and
    ``D(0) = 2 G(w / (2 x))``, the share of a source strip of half-length
    ``x`` in the displacement integral at ``m`` strips from it:
    ``near_table[k, m]`` at ``x / w = k * 0.05`` for the offsets within
    ``2 x / w`` (:data:`_FAR`; a row per ``x / w``, so that the kernel reads
    a source's offsets in order), and for ``m = 1 .. strips`` the asymptote
    beyond, ``D(m) = far[0, m] + (x / w)**2 far[1, m]``.
    """
    log_a0, step, values = displacement_table()
    kappa = np.arange(0.0, _KAPPA_MAX + 2 * _KAPPA_STEP, _KAPPA_STEP)
    kappa[0] = 0.5 * _KAPPA_STEP  # x -> 0: its share is multiplied by x^2
    m = np.arange(int(_FAR * _KAPPA_MAX) + 2, dtype=float)[:, None]

    def G(a):
        log_a = np.clip((np.log(a) - log_a0) / step, 0.0, values.size - 1.0)
        return np.interp(log_a, np.arange(values.size), values)

    near_table = G((m + 0.5) / kappa) - G(np.abs(m - 0.5) / kappa) * np.sign(m - 0.5)
    m = np.arange(strips + 1, dtype=float)
    m[0] = 1.0  # unused
    far = np.stack([0.5 * np.pi * np.log((m + 0.5) / (m - 0.5)),
                    np.pi / 32.0 * (1.0 / (m - 0.5) ** 2 - 1.0 / (m + 0.5) ** 2)])
    return np.ascontiguousarray(near_table.T), far
