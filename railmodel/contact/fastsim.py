"""Kalker's FASTSIM: tangential forces of a Hertz contact (simplified theory).

Sign and axis conventions
-------------------------
Contact-patch axes: x in the rolling direction (the direction the contact
point moves along the rail, i.e. the direction of travel), y lateral in the
contact plane, z the contact normal pointing into the wheel, (x, y, z)
right-handed. With V the rolling speed:

* creepages are the rigid slip velocity of the **wheel relative to the rail**
  at the contact point divided by V: ``xi`` longitudinal, ``eta`` lateral
  (both -), ``phi`` spin = (relative angular velocity about z) / V, 1/m;
* the rigid slip at a point (x, y) of the patch, per unit rolled distance, is
  ``wx = xi - phi y``, ``wy = eta + phi x``;
* the returned ``Fx``, ``Fy`` (N) and ``Mz`` (N m, about the patch centre)
  are exerted **by the rail on the wheel**. They oppose the slip, so in the
  linear (small creepage) limit

      Fx = -G a b C11 xi,   Fy = -G a b (C22 eta + sqrt(a b) C23 phi).

  The forces of the wheel on the rail are their negatives.

Model
-----
Simplified theory (Kalker 1982): the surface displacement is ``u = L p``
with the flexibilities (chosen so that the linear limit equals Kalker's
exact linear theory)

    L1 = 8 a / (3 G C11),  L2 = 8 a / (3 G C22),  L3 = pi a**2 / (4 G sqrt(a b) C23)

(``L3 = pi a sqrt(a/b) / (4 G C23)``). The ellipse is cut into ``ny`` strips
of equal width in y, each strip into ``nx`` elements of equal length between
its leading edge x = a(y) = a sqrt(1 - y**2/b**2), where the traction is zero,
and its trailing edge -a(y). The traction is computed at the element centres
x_k = a(y) - (k + 1/2) dx, marching from the leading edge (first step dx/2,
then dx) with the rigid slip taken at the middle of each step:

    px' = px - h (xi - phi y) / L1
    py' = py - h (eta / L2 + phi x_mid / L3)

and is then saturated at the parabolic traction bound at x_k::

    |p| <= mu p_par(x, y),  p_par = 2 N / (pi a b) (1 - x**2/a**2 - y**2/b**2)

(Kalker's FASTSIM bound, whose integral is N). Forces and moment are the
midpoint-rule sums of traction x element area.

Discretisation: storing the traction at the element centres (rather than
at element edges, as many FASTSIM codes do) makes the linear limit exact to
O(dx**2) (at most 0.7 % on 10 x 10, 0.04 % on 40 x 40) and the saturated results
converge from above and fast (reference case of the tests: Fy/(mu N) =
-0.657, -0.651, -0.648 on 10, 40, 200 squared grids; limit about -0.647),
whereas edge-stored variants converge slowly from below (the figures
-0.612 on 40 x 40 and -0.636 on 200 x 200 quoted in issue 3 are of that
kind). Results on coarse grids are therefore closer to the converged
simplified theory than with edge-stored variants; 10 x 10 is the
recommended production grid (docs/contact_mechanics.md).

References
----------
.. [1] J. J. Kalker, "A fast algorithm for the simplified theory of rolling
   contact", Vehicle System Dynamics 11 (1982) 1-13.
.. [2] J. J. Kalker, Three-Dimensional Elastic Bodies in Rolling Contact,
   Kluwer, 1990, ch. 3 and App. E.
.. [3] E. A. H. Vollebregt, P. Wilders, "FASTSIM2: a second-order accurate
   frictional rolling contact algorithm", Comput. Mech. 47 (2011) 105-116
   (reference case a = 8 mm, b = 4 mm used in the tests).
"""

import math

import numpy as np
from numba import njit

from railmodel.contact.kalker import kalker_coefficients, kalker_coefficients_nb, kalker_rows_nb

__all__ = ["fastsim_nb", "fastsim_patch_nb", "setup_lanes_nb", "march_lanes_nb", "reduce_lanes_nb",
           "setup_strip_lane_nb", "reduce_strip_lane_nb", "fastsim",
           "fastsim_linear", "fastsim_numpy"]


# Flags of the compiled kernel: approximate reciprocals and functions and fused
# multiply-adds let LLVM vectorise the lane loop; no-NaN/no-Inf flags are NOT set,
# so the IEEE semantics the saturation relies on (x/0 = inf) hold. Not "reassoc":
# with it the code compiled in a process and the code numba loads from its
# cache gave different round-off, so a run's numbers depended on whether the
# kernels had been compiled before (same speed without it).
_FASTMATH = {"nsz", "arcp", "contract", "afn"}


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def setup_lanes_nb(work, lane0, a, b, N, xi, eta, phi, G, mu, C11, C22, C23, nx, ny):
    """Fill the ny lanes (strips) of one patch, starting at lane0."""
    cpx, cpy0, cpy1, gq = work[0], work[1], work[2], work[3]
    if N > 0.0 and a > 0.0 and b > 0.0:
        # creepage / flexibility, L1 = 8a/(3 G C11), L2 = 8a/(3 G C22),
        # L3 = pi a^2 / (4 G sqrt(ab) C23); Pa/m
        ux = xi * 3.0 * G * C11 / (8.0 * a)
        uy = eta * 3.0 * G * C22 / (8.0 * a)
        us = phi * 4.0 * G * math.sqrt(a * b) * C23 / (math.pi * a * a)
        bound0 = mu * 2.0 * N / (math.pi * a * b)   # mu p_par at the centre, Pa
    else:
        a, b, ux, uy, us, bound0 = 1.0, 1.0, 0.0, 0.0, 0.0, 0.0
    dy = 2.0 * b / ny
    for j in range(ny):
        lane = lane0 + j
        y = -b + (j + 0.5) * dy
        r2y = 1.0 - (y / b) ** 2
        ay = a * math.sqrt(r2y)           # half-length of the strip
        dx = 2.0 * ay / nx
        cpx[lane] = -(ux - us * y) * dx   # traction change per full step
        cpy0[lane] = -uy * dx
        cpy1[lane] = -us * ay * dx        # times x_mid / a(y)
        gq[lane] = bound0 * r2y


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def march_lanes_nb(work, nx, L):
    """March the first ``L`` lanes from the leading to the trailing edge, saturating at
    the traction bound; leaves the traction sums in work[6:9]."""
    cpx, cpy0, cpy1, gq = work[0], work[1], work[2], work[3]
    px, py, sfx, sfy, sxp = work[4], work[5], work[6], work[7], work[8]
    for lane in range(L):
        px[lane] = 0.0
        py[lane] = 0.0
        sfx[lane] = 0.0
        sfy[lane] = 0.0
        sxp[lane] = 0.0
    s_up = 1.0
    for k in range(nx):
        s = 1.0 - (2.0 * k + 1.0) / nx        # x / a(y) at the element centre
        h = 0.5 if k == 0 else 1.0            # step length / dx
        s_mid = 0.5 * (s + s_up)
        s_up = s
        t = 1.0 - s * s
        for lane in range(L):
            qx = px[lane] + cpx[lane] * h
            qy = py[lane] + (cpy0[lane] + cpy1[lane] * s_mid) * h
            p = math.sqrt(qx * qx + qy * qy)
            g = gq[lane] * t
            f = g / p if p > g else 1.0       # saturation at the traction bound
            qx *= f
            qy *= f
            px[lane] = qx
            py[lane] = qy
            sfx[lane] += qx
            sfy[lane] += qy
            sxp[lane] += s * qy


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def reduce_lanes_nb(work, lane0, a, b, N, nx, ny):
    """Fx, Fy, Mz of one patch from the traction sums of its lanes."""
    sfx, sfy, sxp = work[6], work[7], work[8]
    fx = 0.0
    fy = 0.0
    mz = 0.0
    if N > 0.0 and a > 0.0 and b > 0.0:
        dy = 2.0 * b / ny
        for j in range(ny):
            lane = lane0 + j
            y = -b + (j + 0.5) * dy
            ay = a * math.sqrt(1.0 - (y / b) ** 2)
            da = 2.0 * ay / nx * dy
            fx += sfx[lane] * da
            fy += sfy[lane] * da
            mz += (ay * sxp[lane] - y * sfx[lane]) * da
    return fx, fy, mz


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def setup_strip_lane_nb(work, lane, x_half, width, N, xi, eta, phi, G, mu, a, b, C11, C22, C23, nx):
    """Fill one lane with a strip of a non-elliptic patch (the strip-wise Kik-Piotrowski contact).

    The strip, ``width`` wide, spans ``-x_half .. x_half`` and carries ``N``;
    its traction bound is the parabolic one of that load,
    ``mu 3 N / (4 x_half width) (1 - x**2 / x_half**2)``, and its creepages
    ``xi, eta, phi`` are those at its own centre (the spin's slip across the
    patch is in the strips' own ``xi``). The flexibilities are those of the
    ellipse ``a, b`` (the patch's equivalent one) with Kalker's ``C11, C22,
    C23``.
    """
    cpx, cpy0, cpy1, gq = work[0], work[1], work[2], work[3]
    dx = 2.0 * x_half / nx
    cpx[lane] = -xi * 3.0 * G * C11 / (8.0 * a) * dx
    cpy0[lane] = -eta * 3.0 * G * C22 / (8.0 * a) * dx
    cpy1[lane] = -phi * 4.0 * G * math.sqrt(a * b) * C23 / (math.pi * a * a) * x_half * dx
    gq[lane] = mu * 0.75 * N / (x_half * width)


@njit(cache=True, error_model="numpy", fastmath=_FASTMATH)
def reduce_strip_lane_nb(work, lane, x_half, width, nx):
    """Fx, Fy of a strip lane (:func:`setup_strip_lane_nb`) and Mz about its centre."""
    da = 2.0 * x_half / nx * width
    return work[6, lane] * da, work[7, lane] * da, x_half * work[8, lane] * da


@njit(cache=True)
def fastsim_nb(a, b, N, xi, eta, phi, G, nu, mu, nx, ny, Fx, Fy, Mz):
    """FASTSIM over many patches (compiled; callable from other kernels).

    Parameters
    ----------
    a, b, N, xi, eta, phi, G, nu, mu : 1-D float arrays, one entry per patch
        Semi-axes (m), normal force (N), creepages (-, -, 1/m), shear modulus
        (Pa), Poisson's ratio (-, 0 ... 0.5, not checked here), friction
        coefficient (-). Patches with N <= 0, a <= 0 or b <= 0 get zero.
    nx, ny : int
        Grid: elements per strip (rolling direction) and strips per patch.
    Fx, Fy, Mz : 1-D float arrays (output, same length)
        Forces (N) and spin moment (N m) of the rail on the wheel, patch axes.

    Notes
    -----
    Scheme as in the module docstring. All strips of all patches are
    independent "lanes" marched together element by element, so the inner
    loop over lanes vectorises (SIMD): the element centres lie at the same
    fraction s_k = 1 - (2k + 1)/nx of every strip's half-length, so the
    traction bound is ``bound_lane (1 - s_k**2)``. Kalker's coefficients are
    interpolated per patch from a/b and nu
    (:func:`railmodel.contact.kalker.kalker_coefficients_nb`). Batching all
    patches of a train into one call is about twice as fast per patch as
    calling :func:`fastsim_patch_nb` patch by patch; the contact law
    (:func:`railmodel.contact.wheelset.contact_law`) marches the loaded
    patches of each wheelset together with :func:`setup_lanes_nb`,
    :func:`march_lanes_nb` and :func:`reduce_lanes_nb`.
    """
    n = a.size
    work = np.empty((9, n * ny))
    rows_nu = np.nan
    rows = np.empty((0, 0, 0))
    for i in range(n):
        if N[i] > 0.0 and a[i] > 0.0 and b[i] > 0.0:
            if nu[i] != rows_nu:  # Kalker's table at each patch's Poisson's ratio, once per value in a row
                rows_nu, rows = nu[i], kalker_rows_nb(nu[i])
            c11, c22, c23 = kalker_coefficients_nb(a[i] / b[i], nu[i], rows)
        else:
            c11, c22, c23 = 1.0, 1.0, 1.0
        setup_lanes_nb(work, i * ny, a[i], b[i], N[i], xi[i], eta[i], phi[i], G[i], mu[i],
                     c11, c22, c23, nx, ny)
    march_lanes_nb(work, nx, work.shape[1])
    for i in range(n):
        Fx[i], Fy[i], Mz[i] = reduce_lanes_nb(work, i * ny, a[i], b[i], N[i], nx, ny)


@njit(cache=True)
def fastsim_patch_nb(a, b, N, xi, eta, phi, G, mu, C11, C22, C23, nx, ny):
    """FASTSIM for one contact ellipse (compiled kernel).

    Parameters
    ----------
    a, b : float
        Semi-axes in the rolling and lateral directions, m.
    N : float
        Normal force, N (no traction for N <= 0 or a, b <= 0).
    xi, eta : float
        Longitudinal and lateral creepage, -.
    phi : float
        Spin creepage, 1/m.
    G : float
        Combined shear modulus, Pa.
    mu : float
        Coefficient of friction, -.
    C11, C22, C23 : float
        Kalker's coefficients for this ellipse (:mod:`railmodel.contact.kalker`).
    nx, ny : int
        Elements per strip (rolling direction) and number of strips (lateral).

    Returns
    -------
    Fx, Fy : float
        Tangential force of the rail on the wheel in patch axes, N.
    Mz : float
        Spin moment of the rail on the wheel about the patch normal, N m.

    Notes
    -----
    Same scheme and code as :func:`fastsim_nb` for a single patch; batch
    the patches through :func:`fastsim_nb` where speed matters.
    """
    work = np.empty((9, ny))
    setup_lanes_nb(work, 0, a, b, N, xi, eta, phi, G, mu, C11, C22, C23, nx, ny)
    march_lanes_nb(work, nx, work.shape[1])
    return reduce_lanes_nb(work, 0, a, b, N, nx, ny)


def fastsim(a, b, N, xi, eta, phi, G, nu, mu, nx=10, ny=10):
    """FASTSIM tangential forces of Hertz contact patches (array interface).

    Parameters
    ----------
    a, b : array_like
        Semi-axes in the rolling and lateral directions, m.
    N : array_like
        Normal force, N.
    xi, eta : array_like
        Longitudinal and lateral creepage (wheel relative to rail), -.
    phi : array_like
        Spin creepage, 1/m.
    G : array_like
        Shear modulus, Pa.
    nu : array_like
        Poisson's ratio, 0 ... 0.5.
    mu : array_like
        Coefficient of friction, -.
    nx, ny : int
        Elements per strip (rolling direction) and strips (lateral);
        default 10 x 10, the production grid.

    Returns
    -------
    Fx, Fy, Mz : ndarray
        Forces (N) and spin moment (N m) of the rail on the wheel, in patch
        axes (module docstring), broadcast shape of the inputs.
    """
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                   for v in (a, b, N, xi, eta, phi, G, nu, mu)))
    if not np.all((arrays[7] >= 0.0) & (arrays[7] <= 0.5)):
        raise ValueError("FASTSIM: Poisson's ratio must lie in [0, 0.5]")
    if int(nx) < 1 or int(ny) < 1:
        raise ValueError("FASTSIM: grid sizes nx, ny must be >= 1")
    shape = arrays[0].shape
    flat = [np.array(v).ravel() for v in arrays]
    Fx, Fy, Mz = (np.empty_like(flat[0]) for _ in range(3))
    fastsim_nb(*flat, int(nx), int(ny), Fx, Fy, Mz)
    return Fx.reshape(shape), Fy.reshape(shape), Mz.reshape(shape)


def fastsim_linear(a, b, xi, eta, phi, G, nu):
    """Kalker's linear theory (no saturation): the small-creepage limit.

    Parameters
    ----------
    a, b : array_like
        Semi-axes (rolling, lateral), m.
    xi, eta, phi : array_like
        Creepages (-, -, 1/m), wheel relative to rail.
    G : array_like
        Shear modulus, Pa.
    nu : array_like
        Poisson's ratio.

    Returns
    -------
    Fx, Fy : ndarray
        ``-G a b C11 xi`` and ``-G a b (C22 eta + sqrt(a b) C23 phi)``, N,
        force of the rail on the wheel (Kalker 1967, 1990).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    Gab = np.asarray(G) * a * b
    return -Gab * c11 * np.asarray(xi), -Gab * (c22 * np.asarray(eta) + np.sqrt(a * b) * c23 * np.asarray(phi))


def fastsim_numpy(a, b, N, xi, eta, phi, G, nu, mu, nx=10, ny=10):
    """Plain-numpy FASTSIM, the reference for the compiled kernel.

    Same discretisation, inputs and outputs as :func:`fastsim` (1-D arrays,
    one entry per patch), vectorised over patches and strips with a Python
    loop over the ``nx`` elements of a strip. Used by the tests and as the
    baseline of the speed-up figure; use :func:`fastsim` in models.
    """
    a, b, N, xi, eta, phi, G, nu, mu = (np.atleast_1d(np.asarray(v, dtype=float))
                                        for v in (a, b, N, xi, eta, phi, G, nu, mu))
    active = (N > 0.0) & (a > 0.0) & (b > 0.0)
    c11, c22, c23 = kalker_coefficients(np.where(active, a / np.where(b > 0, b, 1.0), 1.0), nu)
    a_, b_ = np.where(active, a, 1.0), np.where(active, b, 1.0)
    L1 = 8.0 * a_ / (3.0 * G * c11)
    L2 = 8.0 * a_ / (3.0 * G * c22)
    L3 = np.pi * a_ ** 2 / (4.0 * G * np.sqrt(a_ * b_) * c23)
    bound0 = (mu * 2.0 * N / (np.pi * a_ * b_))[:, None]
    dy = 2.0 * b_ / ny
    y = -b_[:, None] + (np.arange(ny) + 0.5) * dy[:, None]          # patch x strip
    r2y = 1.0 - (y / b_[:, None]) ** 2
    ay = a_[:, None] * np.sqrt(r2y)
    dx = 2.0 * ay / nx
    wx = (xi / L1)[:, None] - (phi / L3)[:, None] * y
    px = np.zeros_like(y)
    py = np.zeros_like(y)
    Fx = np.zeros_like(y)
    Fy = np.zeros_like(y)
    Mz = np.zeros_like(y)
    x_up = ay
    for k in range(nx):
        x = ay - (k + 0.5) * dx
        h = x_up - x
        px = px - wx * h
        py = py - ((eta / L2)[:, None] + (phi / L3)[:, None] * 0.5 * (x + x_up)) * h
        x_up = x
        gb = bound0 * (r2y - (x / a_[:, None]) ** 2)
        pabs = np.hypot(px, py)
        f = np.where(pabs > gb, gb / np.where(pabs > 0.0, pabs, 1.0), 1.0)
        px, py = px * f, py * f
        Fx += px
        Fy += py
        Mz += x * py - y * px
    da = dx * dy[:, None]
    out = [np.where(active, np.sum(v * da, axis=1), 0.0) for v in (Fx, Fy, Mz)]
    return out[0], out[1], out[2]
