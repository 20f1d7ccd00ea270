"""Kalker's creepage coefficients C11, C22, C23 of the linear theory.

For an elliptic Hertz contact with semi-axes a (rolling direction) and b
(lateral), shear modulus G and creepages xi (longitudinal), eta (lateral),
phi (spin, 1/m), Kalker's linear theory gives the tangential forces

    Fx = -G a b C11 xi
    Fy = -G a b (C22 eta + sqrt(a b) C23 phi)

(sign: force of the rail on the wheel when the creepages are the rigid slip
of the wheel relative to the rail divided by the rolling speed; see
:mod:`railmodel.contact.fastsim`).

The coefficients are Kalker's Table E3 (Kalker 1990), tabulated for
g = a/b (a < b) and g = b/a (a > b) in 0.1 ... 1.0 and nu = 0, 0.25, 0.5.

Interpolation
-------------
* in the ratio: linear in g between the table rows;
* in Poisson's ratio: linear in 1/C between the nodes nu = 0, 0.25, 0.5.
  For a/b -> 0 the exact values behave as C11 ~ 1/(1 - nu), for which 1/C
  is linear in nu; this keeps the interpolation exact in that limit
  (Vollebregt's CONTACT interpolates 1/C by a parabola through the same
  three nodes; the two agree to better than 0.5 % inside 0.2 <= nu <= 0.3).
* g < 0.1 (very slender ellipses): Kalker's asymptotic expressions for
  g -> 0 (Kalker 1990, App. E; as implemented in CONTACT's ``linrol``),
  multiplied by the constant factor that makes them continuous with the
  table at g = 0.1 (the raw asymptotes differ from the table there by up to
  6.4 %, which would give a force jump in a simulation). g <= 0 or nu outside
  [0, 0.5] raises ValueError in the array interface.

C33 (spin moment due to spin) is not provided: FASTSIM does not need it and
only one source of its table values could be checked.

References
----------
.. [1] J. J. Kalker, Three-Dimensional Elastic Bodies in Rolling Contact,
   Kluwer, 1990, Appendix E, Table E3.
.. [2] J. J. Kalker, On the rolling contact of two elastic bodies in the
   presence of dry friction, PhD thesis, TH Delft, 1967.
.. [3] E. A. H. Vollebregt, CONTACT, src/m_hertz.f90, subroutine ``linrol``
   (Table E3 and the asymptotes), https://github.com/eve70a/CONTACT
   (Apache-2.0); table cross-checked value by value against it.
"""

import math

import numpy as np
from numba import njit

__all__ = [
    "KALKER_NU",
    "KALKER_G",
    "KALKER_TABLE",
    "kalker_coefficients_nb",
    "kalker_coefficients",
    "kalker_rows_nb",
]

#: Poisson's ratios of the table columns.
KALKER_NU = np.array([0.0, 0.25, 0.5])
#: Table rows: g = 0.1, 0.2, ..., 1.0 (g = a/b in case 0, g = b/a in case 1).
KALKER_G = np.linspace(0.1, 1.0, 10)
#: KALKER_TABLE[case, row, coefficient, nu]: case 0 a <= b (g = a/b), case 1
#: a > b (g = b/a); coefficient 0 = C11, 1 = C22, 2 = C23; nu = 0, 0.25, 0.5.
#: Kalker (1990) Table E3, as in CONTACT's m_hertz.f90.
KALKER_TABLE = np.array([
    [   # a/b = 0.1 ... 1.0
        [[2.51, 3.31, 4.85], [2.51, 2.52, 2.53], [0.334, 0.473, 0.731]],
        [[2.59, 3.37, 4.81], [2.59, 2.63, 2.66], [0.483, 0.603, 0.809]],
        [[2.68, 3.44, 4.80], [2.68, 2.75, 2.81], [0.607, 0.715, 0.889]],
        [[2.78, 3.53, 4.82], [2.78, 2.88, 2.98], [0.720, 0.823, 0.977]],
        [[2.88, 3.62, 4.83], [2.88, 3.01, 3.14], [0.827, 0.929, 1.07]],
        [[2.98, 3.72, 4.91], [2.98, 3.14, 3.31], [0.930, 1.03, 1.18]],
        [[3.09, 3.81, 4.97], [3.09, 3.28, 3.48], [1.03, 1.14, 1.29]],
        [[3.19, 3.91, 5.05], [3.19, 3.41, 3.65], [1.13, 1.25, 1.40]],
        [[3.29, 4.01, 5.12], [3.29, 3.54, 3.82], [1.23, 1.36, 1.51]],
        [[3.40, 4.12, 5.20], [3.40, 3.67, 3.98], [1.33, 1.47, 1.63]],
    ],
    [   # b/a = 0.1 ... 1.0
        [[10.7, 11.7, 12.9], [10.7, 12.8, 16.0], [12.2, 14.6, 18.0]],
        [[6.96, 7.78, 8.82], [6.96, 8.14, 9.79], [5.72, 6.63, 7.89]],
        [[5.57, 6.34, 7.34], [5.57, 6.40, 7.51], [3.79, 4.32, 5.01]],
        [[4.84, 5.57, 6.57], [4.84, 5.48, 6.31], [2.88, 3.24, 3.70]],
        [[4.37, 5.10, 6.11], [4.37, 4.90, 5.56], [2.35, 2.62, 2.96]],
        [[4.06, 4.78, 5.80], [4.06, 4.50, 5.04], [2.01, 2.23, 2.50]],
        [[3.82, 4.54, 5.58], [3.82, 4.21, 4.67], [1.76, 1.95, 2.18]],
        [[3.65, 4.36, 5.42], [3.65, 3.99, 4.39], [1.58, 1.75, 1.94]],
        [[3.51, 4.22, 5.30], [3.51, 3.81, 4.16], [1.44, 1.59, 1.77]],
        [[3.40, 4.12, 5.20], [3.40, 3.67, 3.98], [1.33, 1.47, 1.63]],
    ],
])


@njit(cache=True)
def _table_value(table, case, row, coef, nu):
    """Table entry at a row, interpolated linearly in 1/C over nu."""
    if nu <= 0.25:
        w = nu / 0.25
        inv = (1.0 - w) / table[case, row, coef, 0] + w / table[case, row, coef, 1]
    else:
        w = (nu - 0.25) / 0.25
        inv = (1.0 - w) / table[case, row, coef, 1] + w / table[case, row, coef, 2]
    return 1.0 / inv


@njit(cache=True)
def kalker_rows_nb(nu):
    """Kalker's Table E3 at Poisson's ratio ``nu`` (linear in 1/C between its columns): ``rows[case, row,
    coefficient]``, for :func:`kalker_coefficients_nb` (computed once per material)."""
    rows = np.empty(KALKER_TABLE.shape[:3])
    for case in range(rows.shape[0]):
        for row in range(rows.shape[1]):
            for coef in range(rows.shape[2]):
                rows[case, row, coef] = _table_value(KALKER_TABLE, case, row, coef, nu)
    return rows


@njit(cache=True)
def _table_coefficients(rows, case, g):
    """C11, C22, C23 for 0.1 <= g <= 1, linear in g between the rows of :func:`kalker_rows_nb`."""
    x = (g - 0.1) * 10.0
    row = int(x)
    if row > 8:
        row = 8
    if row < 0:
        row = 0
    w = x - row
    c11 = (1.0 - w) * rows[case, row, 0] + w * rows[case, row + 1, 0]
    c22 = (1.0 - w) * rows[case, row, 1] + w * rows[case, row + 1, 1]
    c23 = (1.0 - w) * rows[case, row, 2] + w * rows[case, row + 1, 2]
    return c11, c22, c23


@njit(cache=True)
def _asymptotic_coefficients(case, g, nu):
    """Kalker's g -> 0 asymptotes (Kalker 1990, App. E; CONTACT linrol)."""
    pi = math.pi
    if case == 0:   # a << b
        c11 = pi * pi / (4.0 * (1.0 - nu))
        c22 = pi * pi / 4.0
        c23 = pi * math.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    else:           # b << a
        al = math.log(16.0 / (g * g))
        c11 = 2.0 * pi / ((al - 2.0 * nu) * g) * (1.0 + (3.0 - math.log(4.0)) / (al - 2.0 * nu))
        q = (1.0 - nu) * al + 2.0 * nu
        c22 = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / q) / q
        c23 = 2.0 * pi / (3.0 * g ** 1.5 * ((1.0 - nu) * al - 2.0 + 4.0 * nu))
    return c11, c22, c23


@njit(cache=True)
def kalker_coefficients_nb(a_over_b, nu, rows):
    """Kalker's creepage coefficients for one contact ellipse (compiled).

    Parameters
    ----------
    a_over_b : float
        Semi-axis ratio a/b (a rolling direction, b lateral), > 0.
    nu : float
        Poisson's ratio, 0 <= nu <= 0.5 (not checked here).
    rows : ndarray
        :func:`kalker_rows_nb` of ``nu``.

    Returns
    -------
    C11, C22, C23 : float
        Dimensionless coefficients of Kalker's linear theory (Table E3,
        interpolated as described in the module docstring).
    """
    if a_over_b <= 1.0:
        case, g = 0, a_over_b
    else:
        case, g = 1, 1.0 / a_over_b
    if g >= 0.1:
        return _table_coefficients(rows, case, g)
    t11, t22, t23 = _table_coefficients(rows, case, 0.1)
    s11, s22, s23 = _asymptotic_coefficients(case, 0.1, nu)
    c11, c22, c23 = _asymptotic_coefficients(case, g, nu)
    return c11 * t11 / s11, c22 * t22 / s22, c23 * t23 / s23


@njit(cache=True)
def _kalker_array(ab, nu, c11, c22, c23):
    rows_nu = np.nan
    rows = np.empty((0, 0, 0))
    for i in range(ab.size):
        if nu[i] != rows_nu:  # the table at each Poisson's ratio, once per value in a row
            rows_nu, rows = nu[i], kalker_rows_nb(nu[i])
        c11[i], c22[i], c23[i] = kalker_coefficients_nb(ab[i], nu[i], rows)


def kalker_coefficients(a_over_b, nu):
    """Kalker's creepage coefficients C11, C22, C23, array version.

    Parameters
    ----------
    a_over_b : array_like
        Semi-axis ratio a/b (a in the rolling direction), > 0.
    nu : array_like
        Poisson's ratio, 0 <= nu <= 0.5. Broadcasts with ``a_over_b``.

    Returns
    -------
    C11, C22, C23 : ndarray
        Dimensionless coefficients (Kalker 1990, Table E3; see module doc).

    Raises
    ------
    ValueError
        If a ratio is not positive and finite or nu is outside [0, 0.5].
    """
    ab, nu = np.broadcast_arrays(np.asarray(a_over_b, dtype=float), np.asarray(nu, dtype=float))
    if not (np.all(np.isfinite(ab)) and np.all(ab > 0.0)):
        raise ValueError("Kalker coefficients need a finite semi-axis ratio a/b > 0")
    if not np.all((nu >= 0.0) & (nu <= 0.5)):
        raise ValueError("Kalker coefficients are tabulated for Poisson's ratio 0 <= nu <= 0.5")
    shape = ab.shape
    ab, nu = np.array(ab).ravel(), np.array(nu).ravel()
    c11, c22, c23 = np.empty_like(ab), np.empty_like(ab), np.empty_like(ab)
    _kalker_array(ab, nu, c11, c22, c23)
    return c11.reshape(shape), c22.reshape(shape), c23.reshape(shape)
