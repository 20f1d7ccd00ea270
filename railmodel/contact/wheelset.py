"""Wheel-rail forces of rigid wheelsets: run-time contact law and a static evaluator.

Axes and signs
--------------
Track axes are right-handed: x in the direction of travel, y to the left, z
up; yaw is the rotation about z (positive turns the nose left), roll about x
(positive lifts the left wheel). The wheelset orientation is
``A = Rx(roll) Rz(yaw)`` (columns: wheelset axes in track axes). Side 0 is
the left wheel (track +y), side 1 the right one; slot 0 of a wheel is its
tread zone, slot 1 its flange zone (regions of the wheel profile,
:mod:`railmodel.contact.tables`).

Patch axes (those of :mod:`railmodel.contact.fastsim`): ``n`` the rail's
surface normal pointing into the wheel, ``e_x`` the track x axis (the rail is
prismatic, so ``e_x`` lies in the tangent plane), ``e_y = n x e_x``
(roughly +y on both wheels). Creepages are the wheel's rigid slip velocity
relative to the rail divided by the rolling speed ``V = max(|v_x|, v_min)``:

    xi = (v_P . e_x) / V,  eta = (v_P . e_y) / V,  spin = (omega . n) / V

with ``v_P = v + omega x (P - O)`` the velocity of the wheel material at the
contact point P, O the wheelset centre (exact rigid-body kinematics; with the
contact point lead of a yawed wheelset this gives the classical
``eta = -yaw / cos(gamma)`` in flange contact).

Normal contact (multi-Hertzian)
-------------------------------
Each zone of the contact table (:mod:`railmodel.contact.tables`) is a Hertz
ellipse. Its vertical gap at run time is

    g = g_table(y) + (h - h_table(y)) + c (d_roll + tan(gamma) yaw**2 / 2),
    c = a - r tan(gamma)

(``h`` axle height, ``d_roll`` roll away from the table's rigid-contact roll,
both seen in the wheel's side frame, ``a`` the lateral distance of the contact
point from the wheelset centre, ``r`` the rolling radius): the first-order
effect of rolling about the axle centre, which moves a flange contact
laterally by ``r d_roll``, and the second-order effect of yaw on the
wheel's silhouette (:mod:`railmodel.contact.geometry`). The yaw lead of
the contact point is ``x = yaw_side (r tan(gamma) - a)``; its height is
taken midway between the rail surface and the undeformed wheel surface. The normal
penetration is ``delta = -g cos(gamma)``, the normal force
``k delta^1.5 (1 + alpha d(delta)/dt)`` (Hunt-Crossley), with
``d(delta)/dt = -v_P . n``.

Normal contact (Kik-Piotrowski strips)
--------------------------------------
With ``ContactMaterial(normal_contact="kik_piotrowski")`` the fixed strips
of the wheel (:func:`railmodel.contact.geometry.wheel_strips`) take the
zones' place: each strip's gap is its table gap corrected as above with its
own position, radius and contact angle, the strips that overlap carry the
Kik-Piotrowski pressure (:mod:`railmodel.contact.kik_piotrowski`), each
normal to its surface and damped by its own rate of approach, and each is a
FASTSIM lane (:func:`strip_contact_nb`).

Run-time entry point
--------------------
:func:`contact_law` has the signature of the contact-law interface of
:mod:`railmodel.model.contact_object` (one wheelset per call, compiled);
:func:`train_contact_nb` calls it for every wheelset of a train in one
compiled call: arrays in, arrays out. Parameters are packed by
:func:`law_params`.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import brentq

from railmodel.contact.fastsim import (fastsim_patch_nb, march_lanes_nb, reduce_lanes_nb, reduce_strip_lane_nb,
                                       setup_lanes_nb, setup_strip_lane_nb)
from railmodel.contact.fields import PATCH_FIELDS
from railmodel.contact.geometry import STRIP_FIELDS, STRIP_WIDTH, place_pair, wheelset_contact
from railmodel.contact.hertz import contact_modulus, hertz_constants
from railmodel.contact.kalker import kalker_coefficients_nb, kalker_rows_nb
from railmodel.contact.kik_piotrowski import (
    VIRTUAL_PENETRATION, WINDOW, box_sums_nb, kernel_table, pressure_work, sliding_max_nb, strip_pressure_nb,
)
from railmodel.contact.tables import FIELD as TF
from railmodel.contact.tables import TABLE_FIELDS, table_point_nb, table_weights_nb
from railmodel.errors import RailmodelError

#: number of per-patch output fields (names, units and meanings: railmodel.contact.fields)
N_PATCH_FIELDS = len(PATCH_FIELDS)
PF = {name: i for i, name in enumerate(PATCH_FIELDS)}
STRIP_FIELD = {name: i for i, name in enumerate(STRIP_FIELDS)}

#: the normal contact models of :class:`ContactMaterial`, in the order of their code in the law's parameters
NORMAL_CONTACT = ("hertz", "kik_piotrowski")

#: production FASTSIM grid (elements per strip, strips): the grid of the
#: Exudyn probe (docs/performance.md); Fy/(mu N) of the Vollebregt reference
#: case at 10 x 10 is within 0.02 of the 40 x 40 value (tests/test_wheelset.py)
FASTSIM_GRID = (10, 10)


@dataclass(frozen=True)
class ContactMaterial:
    """Elastic, friction and damping parameters of the wheel-rail contact.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus of wheel and rail steel, Pa (210 GPa, EN 13674-1 / EN 13262).
    poisson_ratio : float
        Poisson's ratio, - (0.28, the value of Kalker's tables used for steel).
    friction : float
        Coefficient of friction, - (0.3 dry-ish rail, a common simulation value).
    damping : float
        Hunt-Crossley factor alpha, s/m: restitution ``e = 1 - 2/3 alpha v``;
        1.0 s/m gives e = 0.93 at an approach of 0.1 m/s.
    min_speed : float
        Creepages are divided by ``max(|v_x|, min_speed)``, m/s.
    grid : tuple of int
        FASTSIM grid (elements per strip, strips).
    normal_contact : {"hertz", "kik_piotrowski"}
        Normal contact model: one Hertz ellipse per zone of the contact table
        (multi-Hertzian), or the strip-wise non-Hertzian patches of
        :mod:`railmodel.contact.kik_piotrowski` (conformal contact: worn
        switches, flange roots).
    virtual_penetration : float
        Kik-Piotrowski's virtual penetration share eps, - (0.55, Piotrowski & Kik 2008).
    strips_from : float
        With ``normal_contact="kik_piotrowski"``: track position from which
        the strips apply, m; before it the Hertz ellipses (the plain rails
        before a switch). Default: everywhere.
    """

    youngs_modulus: float = 210e9
    poisson_ratio: float = 0.28
    friction: float = 0.3
    damping: float = 1.0
    min_speed: float = 0.1
    grid: tuple = FASTSIM_GRID
    normal_contact: str = "hertz"
    virtual_penetration: float = VIRTUAL_PENETRATION
    strips_from: float = -math.inf

    def __post_init__(self):
        if self.normal_contact not in NORMAL_CONTACT:
            raise RailmodelError(f"normal_contact = {self.normal_contact!r}: expected one of {NORMAL_CONTACT}")
        if not 0.0 < self.virtual_penetration < 1.0:
            raise RailmodelError(f"virtual_penetration = {self.virtual_penetration}: expected a share in (0, 1)")

    @property
    def shear_modulus(self):
        """G = E / (2 (1 + nu)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def contact_modulus(self):
        """E* of two equal steel bodies, Pa."""
        return float(contact_modulus(self.youngs_modulus, self.poisson_ratio))


def law_params(table, material):
    """Pack a contact table and a material into the ``params`` tuple of :func:`contact_law`.

    Parameters
    ----------
    table : ContactTable
    material : ContactMaterial

    Returns
    -------
    tuple
        Table arrays, material vector ``(r0, G, nu, mu, alpha, v_min, model, eps,
        strip width, strips_from)`` (``model`` the index in :data:`NORMAL_CONTACT`), FASTSIM grid, work
        arrays, the strips' arrays: strips, strip gaps, the tabulated G
        of :mod:`railmodel.contact.kik_piotrowski` and their work arrays, and
        Kalker's table at the material's Poisson's ratio
        (:func:`railmodel.contact.kalker.kalker_rows_nb`). The data are
        read-only, the work arrays writable
        (:func:`railmodel.model.contact_object.thread_params`).
    """
    if abs(table.E_star - material.contact_modulus) > 1e-6 * table.E_star:
        raise RailmodelError(
            f"contact table was built for E* = {table.E_star:.4g} Pa, the material has "
            f"{material.contact_modulus:.4g} Pa: rebuild the table with E_star=material.contact_modulus"
        )
    m = np.array([
        table.wheel_radius, material.shear_modulus, material.poisson_ratio,
        material.friction, material.damping, material.min_speed,
        NORMAL_CONTACT.index(material.normal_contact), material.virtual_penetration, STRIP_WIDTH,
        material.strips_from,
    ])
    grid = np.array(material.grid, dtype=np.int64)
    # work arrays of the kernel (interpolated zones, contact point, the patches' FASTSIM lanes and their
    # kinematics), writable: a thread calling the law needs its own (the data are read-only, _read_only)
    slots = 2 * table.zones.shape[3]
    n = len(table.strips)
    work = (np.empty((2, table.zones.shape[3], len(TABLE_FIELDS))), np.empty(3),
            np.empty((9, max(slots * int(grid[1]), 2 * n))), np.empty((slots, N_PATCH_KINEMATICS)),
            np.empty((slots, 3)), np.empty(slots, dtype=np.int64))
    angle = table.strips[:, STRIP_FIELD["angle"]]
    trig = np.ascontiguousarray(np.stack([np.cos(angle), np.sin(angle)], axis=-1))
    # per strip, bounds on |c| (m) and |tan| of its contact angle for roll within STRIP_ANGLE: the gap
    # correction of strip_contact_nb is at most |h - h0| + c_max (|droll| + tan_max yaw^2 / 2)
    arm, radius = table.strips[:, STRIP_FIELD["arm"]], table.strips[:, STRIP_FIELD["radius"]]
    steepest = np.abs(angle) + STRIP_ANGLE
    tan_max = np.where(steepest < 0.5 * np.pi, np.tan(steepest), np.inf)  # no bound at 90 deg: never skipped
    reach = np.ascontiguousarray(np.stack([arm + radius * (STRIP_ANGLE + tan_max), tan_max], axis=-1))
    strip_work = (np.empty(n), np.empty(n), np.empty(n), np.empty(n))  # penetration, half-length, scale, I1
    lane_work = (np.empty((2 * n, N_LANE_FIELDS)),) + pressure_work(n, STRIP_WIDTH)
    shift0, dshift, *table_data = table.kernel_arrays()
    return ((shift0, dshift) + _read_only(*table_data, m, grid) + work
            + _read_only(*table.strip_arrays(), *kernel_table(n)) + strip_work + _read_only(trig, reach) + lane_work
            + _read_only(kalker_rows_nb(material.poisson_ratio)))


def _read_only(*arrays):
    """Read-only views of the law's data: shared by the threads that call the law at once
    (:func:`railmodel.model.contact_object.thread_params`), which copy its writable work arrays."""
    views = tuple(a.view() for a in arrays)
    for view in views:
        view.flags.writeable = False
    return views


# None of these kernels is cached on its own: they are inlined into the kernels that call them (the contact
# object's, train_contact_nb), which are cached with the whole package's stamp (railmodel.files).
#: per patch, what :func:`patch_normal_nb` hands to the tangential problem and :func:`patch_add_nb`:
#: N, a, b, creepages xi, eta, spin, then the patch axes y1, y2, n1, n2
N_PATCH_KINEMATICS = 10


@njit(inline="always")
def patch_normal_nb(side, delta, gamma, r, k, ca, cb, v, w, speed, alpha, rec, kin):
    """Creepages, normal force and ellipse of one Hertz patch (the part of :func:`patch_force_nb` before FASTSIM).

    Writes the patch's kinematic fields into ``rec`` (all of its fields,
    zero, without contact) and into ``kin`` (:data:`N_PATCH_KINEMATICS`)
    N, a, b, xi, eta, spin, y1, y2, n1, n2. Returns True if the patch is
    loaded.
    """
    sg = 1.0 if side == 0 else -1.0
    sgam, cgam = math.sin(gamma), math.cos(gamma)
    n1, n2 = -sg * sgam, cgam  # rail normal into the wheel
    y1, y2 = cgam, sg * sgam  # e_y = n x e_x = (0, y1, y2)
    vp0 = v[0] + w[1] * r[2] - w[2] * r[1]
    vp1 = v[1] + w[2] * r[0] - w[0] * r[2]
    vp2 = v[2] + w[0] * r[1] - w[1] * r[0]
    xi = vp0 / speed
    eta = (vp1 * y1 + vp2 * y2) / speed
    spin = (w[1] * n1 + w[2] * n2) / speed
    rec[PF_CREEPAGE_LONG] = xi
    rec[PF_CREEPAGE_LAT] = eta
    rec[PF_SPIN] = spin
    rec[PF_PENETRATION] = delta
    if delta <= 0.0:
        for f in (PF_NORMAL, PF_CREEP_LONG, PF_CREEP_LAT, PF_Y, PF_Q, PF_A, PF_B, PF_P0, PF_MZ):
            rec[f] = 0.0
        return False
    rate = -(vp1 * n1 + vp2 * n2)
    sd = math.sqrt(delta)
    N = k * delta * sd * (1.0 + alpha * rate)
    if N < 0.0:
        N = 0.0
    kin[0], kin[1], kin[2], kin[3], kin[4], kin[5] = N, ca * sd, cb * sd, xi, eta, spin
    kin[6], kin[7], kin[8], kin[9] = y1, y2, n1, n2
    return True


@njit(inline="always")
def add_force_nb(r, N, Fx, Fy, Mz, y1, y2, n1, n2, force, moment):
    """Add a normal force ``N`` (along ``n = (0, n1, n2)``) and creep forces ``Fx, Fy, Mz`` (along x,
    ``e_y = (0, y1, y2)`` and about ``n``) at the point ``r`` to the wheelset's resultant; returns the
    lateral and vertical components ``f1, f2`` of the force, track axes."""
    f0 = Fx
    f1 = Fy * y1 + N * n1
    f2 = Fy * y2 + N * n2
    force[0] += f0
    force[1] += f1
    force[2] += f2
    moment[0] += r[1] * f2 - r[2] * f1
    moment[1] += r[2] * f0 - r[0] * f2 + Mz * n1
    moment[2] += r[0] * f1 - r[1] * f0 + Mz * n2
    return f1, f2


@njit(inline="always")
def patch_add_nb(side, r, kin, Fx, Fy, Mz, force, moment, rec):
    """Add a loaded patch's normal and creep forces (FASTSIM's ``Fx, Fy, Mz``) to the wheelset's resultant."""
    sg = 1.0 if side == 0 else -1.0
    N, a, b, y1, y2, n1, n2 = kin[0], kin[1], kin[2], kin[6], kin[7], kin[8], kin[9]
    f1, f2 = add_force_nb(r, N, Fx, Fy, Mz, y1, y2, n1, n2, force, moment)
    rec[PF_NORMAL] = N
    rec[PF_CREEP_LONG] = Fx
    rec[PF_CREEP_LAT] = Fy
    rec[PF_Y] = -sg * f1
    rec[PF_Q] = f2
    rec[PF_A] = a
    rec[PF_B] = b
    rec[PF_P0] = 1.5 * N / (math.pi * a * b)
    rec[PF_MZ] = Mz


# Not cached on its own: inlined into the kernels that call it, which are cached (railmodel.files).
@njit(inline="always")
def patch_force_nb(side, delta, gamma, r, k, ca, cb, v, w, speed, G, nu, kalker, mu, alpha, nx, ny,
                   force, moment, rec):
    """Normal and tangential force of one Hertz patch, added to the wheelset's resultant.

    Parameters
    ----------
    side : int
        0 left wheel, 1 right wheel.
    delta : float
        Normal penetration, m (no contact if <= 0).
    gamma : float
        Contact angle in the wheel's side frame, rad (positive towards the flange).
    r : ndarray (3,)
        Contact point relative to the wheelset centre, track axes, m.
    k, ca, cb : float
        Hertz constants (:func:`railmodel.contact.hertz.hertz_constants_nb`).
    v, w : ndarray (3,)
        Velocity of the wheelset centre and angular velocity, track axes.
    speed : float
        Rolling speed dividing the creepages, m/s, > 0.
    G, nu, mu, alpha : float
        Shear modulus (Pa), Poisson's ratio, friction, Hunt-Crossley factor (s/m).
    kalker : ndarray
        :func:`railmodel.contact.kalker.kalker_rows_nb` of ``nu``.
    nx, ny : int
        FASTSIM grid.
    force, moment : ndarray (3,)
        Resultant force of the rails on the wheelset and its moment about the
        wheelset centre, track axes; this patch's share is added.
    rec : ndarray (N_PATCH_FIELDS,)
        Written: the patch's fields :data:`PATCH_FIELDS` (kinematic fields
        are written even without contact).

    Notes
    -----
    :func:`patch_normal_nb`, Kalker's coefficients and FASTSIM for this patch
    alone (:func:`railmodel.contact.fastsim.fastsim_patch_nb`), then
    :func:`patch_add_nb`. :func:`contact_law` does the same for all patches
    of a wheelset with one FASTSIM march over their strips.
    """
    kin = np.empty(N_PATCH_KINEMATICS)
    if not patch_normal_nb(side, delta, gamma, r, k, ca, cb, v, w, speed, alpha, rec, kin):
        return
    N, a, b = kin[0], kin[1], kin[2]
    c11, c22, c23 = kalker_coefficients_nb(a / b, nu, kalker)
    Fx, Fy, Mz = fastsim_patch_nb(a, b, N, kin[3], kin[4], kin[5], G, mu, c11, c22, c23, nx, ny)
    patch_add_nb(side, r, kin, Fx, Fy, Mz, force, moment, rec)


# field indices as module constants, for the compiled kernels
PF_NORMAL, PF_CREEP_LONG, PF_CREEP_LAT, PF_Y, PF_Q = (PF[n] for n in PATCH_FIELDS[:5])
PF_X, PF_YC, PF_YW, PF_GAMMA = (PF[n] for n in PATCH_FIELDS[5:9])
PF_CREEPAGE_LONG, PF_CREEPAGE_LAT, PF_SPIN, PF_PENETRATION = (PF[n] for n in PATCH_FIELDS[9:13])
PF_YR, PF_A, PF_B, PF_P0, PF_MZ = (PF[n] for n in PATCH_FIELDS[13:])
TF_GAP, TF_YC, TF_ZC, TF_YR, TF_YW = TF["gap"], TF["y_contact"], TF["z_contact"], TF["y_rail"], TF["y_wheel"]
TF_GAMMA, TF_R, TF_K, TF_CA, TF_CB = (TF["contact_angle"], TF["rolling_radius"], TF["hertz_k"],
                                      TF["hertz_ca"], TF["hertz_cb"])


#: roll and yaw (rad) within which the strips' bound on the motion away from the table state holds
#: (:func:`law_params`); a derailing wheelset stays well inside it
STRIP_ANGLE = 0.05
#: per strip lane of the Kik-Piotrowski law: side, strip, N, sin and cos of the contact angle, the contact
#: point (3), creepages xi, eta, spin, penetration, half-length, pressure scale
N_LANE_FIELDS = 14


@njit(inline="always")
def hertz_patches_nb(params, lateral, height, height0, roll, roll0, yaw, v, w, speed, vertical, patches):
    """The Hertz patches of one wheelset (one per zone slot of the table): normal forces and FASTSIM lanes.

    Returns the number of loaded patches, whose kinematics, points and slots
    are in the work arrays of ``params`` (:func:`contact_law`).
    """
    z, r, lanes, kin, points, which = params[8:14]
    m, grid = params[6], params[7]
    G, nu, mu, alpha = m[1], m[2], m[3], m[4]
    nx, ny = grid[0], grid[1]
    loaded = 0  # patches in contact: their FASTSIM strips lie side by side in ``lanes``
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        droll = sg * (roll - roll0)
        for slot in range(z.shape[1]):
            zf = z[side, slot]
            rec = patches[side, slot]
            gamma = zf[TF_GAMMA]
            rad = zf[TF_R]
            tg = math.tan(gamma)
            arm = zf[TF_YC] - sg * lateral
            c = arm - rad * tg
            gap = zf[TF_GAP] + (height - height0) + c * (droll + 0.5 * tg * yaw * yaw)
            delta = -gap * math.cos(gamma)
            r[0] = -sg * yaw * c
            r[1] = sg * zf[TF_YC] - lateral
            r[2] = zf[TF_ZC] + 0.5 * gap - vertical  # midway between rail and wheel surface
            rec[PF_X] = r[0]
            rec[PF_YC] = sg * zf[TF_YC]
            rec[PF_YW] = zf[TF_YW]
            rec[PF_YR] = zf[TF_YR]
            rec[PF_GAMMA] = gamma
            q = loaded
            if patch_normal_nb(side, delta, gamma, r, zf[TF_K], zf[TF_CA], zf[TF_CB], v, w, speed, alpha, rec,
                               kin[q]):
                N, a, b = kin[q, 0], kin[q, 1], kin[q, 2]
                c11, c22, c23 = kalker_coefficients_nb(a / b, nu, params[-1])
                setup_lanes_nb(lanes, q * ny, a, b, N, kin[q, 3], kin[q, 4], kin[q, 5], G, mu, c11, c22, c23, nx, ny)
                points[q, 0], points[q, 1], points[q, 2] = r[0], r[1], r[2]
                which[q] = side * z.shape[1] + slot
                loaded += 1
    return loaded


@njit(inline="always")
def strip_contact_nb(params, s, lateral, height, height0, roll, roll0, yaw, v, w, speed, force, moment, patches):
    """The Kik-Piotrowski contact of one wheelset (:mod:`railmodel.contact.kik_piotrowski`), forces and records.

    Each wheel's strips get their gap from the table and the wheelset's
    motion away from the table state (as a zone's, module docstring); the
    strips in contact carry the local Kik-Piotrowski pressure
    (:func:`railmodel.contact.kik_piotrowski.strip_pressure_nb`), each normal
    to its own surface and damped by its own rate of approach, and each is a
    FASTSIM lane (:func:`railmodel.contact.fastsim.setup_strip_lane_nb`)
    with the creepages at its centre and the flexibility of the equivalent
    ellipse of the strips within the window around it (the largest
    half-length, the same area). Nothing depends on how the strips in
    contact group into patches, so the forces are continuous where patches
    appear, join or part. A wheel's two records (tread, flange) sum the
    strips of its two regions.
    """
    (shift0, dshift, station, roll_t, height_t, zones_t, m, grid, z, r, lanes, kin, points, which,
     strips, strip_gap, near_table, far, pen, half_length, scale, i1, trig, reach, lane_data, window_max, queue,
     box, kalker) = params
    G, nu, mu, alpha, eps, width = m[1], m[2], m[3], m[4], m[7], m[8]
    E_star = G / (1.0 - nu)  # E / (2 (1 - nu^2)) with G = E / (2 (1 + nu))
    nx = grid[0]
    n = strips.shape[0]
    window = int(WINDOW / width)
    i0, i1_, j0, c00, c01, c10, c11 = table_weights_nb(station, roll_t.shape[1], shift0, dshift, s, lateral)
    L = 0
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        rs = sg * roll
        droll = rs - sg * roll0
        crs, srs = math.cos(rs), math.sin(rs)
        lo, hi = n, 0
        g00, g01 = strip_gap[i0, j0, side], strip_gap[i0, j0 + 1, side]
        g10, g11 = strip_gap[i1_, j0, side], strip_gap[i1_, j0 + 1, side]
        # a strip farther from the rail than the wheelset's motion away from the table state can bring it
        # (its bound, reach) does not touch: skipped
        rise, tilt, twist = abs(height - height0), abs(droll), 0.5 * yaw * yaw
        for j in range(n):
            f = c00 * g00[j] + c01 * g01[j] + c10 * g10[j] + c11 * g11[j]
            if f > rise + reach[j, 0] * (tilt + reach[j, 1] * twist):
                pen[j] = -1.0
                continue
            ca = trig[j, 0] * crs - trig[j, 1] * srs
            ta = (trig[j, 1] * crs + trig[j, 0] * srs) / ca
            c = strips[j, 1] * crs + strips[j, 2] * srs - strips[j, 2] * ta
            pen[j] = -(f + (height - height0) + c * (droll + 0.5 * ta * yaw * yaw)) * ca
            if pen[j] > 0.0:
                lo = min(lo, j)
                hi = j + 1
        if hi <= lo or strip_pressure_nb(pen, strips[:, 4], lo, hi, width, eps, E_star, near_table, far,
                                         half_length, scale, i1, window_max, queue, box) == 0:
            continue
        # the equivalent ellipse of the strips within the window around each: largest half-length, area
        sliding_max_nb(half_length, lo, hi, window, queue, window_max)
        box_sums_nb(half_length, lo, hi, 2 * window + 1, box[0])
        for j in range(lo, hi):
            x = half_length[j]
            if x == 0.0:
                continue
            sa = trig[j, 1] * crs + trig[j, 0] * srs
            ca = trig[j, 0] * crs - trig[j, 1] * srs
            dY = strips[j, 1] * crs + strips[j, 2] * srs
            r[0] = -sg * yaw * (dY - strips[j, 2] * sa / ca)
            r[1] = sg * dY
            r[2] = strips[j, 1] * srs - strips[j, 2] * crs + 0.5 * pen[j] / ca  # midway between wheel and rail
            n1, n2 = -sg * sa, ca
            vp0 = v[0] + w[1] * r[2] - w[2] * r[1]
            vp1 = v[1] + w[2] * r[0] - w[0] * r[2]
            vp2 = v[2] + w[0] * r[1] - w[1] * r[0]
            N = scale[j] * 0.5 * math.pi * x * x * width * (1.0 - alpha * (vp1 * n1 + vp2 * n2))
            if N <= 0.0:
                continue
            a_e = window_max[j]
            b_e = 2.0 * width * box[0, j - lo + window] / (math.pi * a_e)
            C11, C22, C23 = kalker_coefficients_nb(a_e / b_e, nu, kalker)
            xi = vp0 / speed
            eta = (vp1 * ca + vp2 * sg * sa) / speed
            spin = (w[1] * n1 + w[2] * n2) / speed
            setup_strip_lane_nb(lanes, L, x, width, N, xi, eta, spin, G, mu, a_e, b_e, C11, C22, C23, nx)
            d = lane_data[L]
            d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7] = side, j, N, sa, ca, r[0], r[1], r[2]
            d[8], d[9], d[10], d[11], d[12], d[13] = xi, eta, spin, pen[j], x, scale[j]
            L += 1
    if L > 0:
        march_lanes_nb(lanes, nx, L)
    for side in range(2):
        for slot in range(z.shape[1]):
            rec = patches[side, slot]
            for f in range(rec.size):
                rec[f] = 0.0
            kin[side * z.shape[1] + slot, 0] = 0.0  # sin and cos sums of the contact angle
            kin[side * z.shape[1] + slot, 1] = 0.0
    for q in range(L):
        d = lane_data[q]
        side, j, N, sa, ca = int(d[0]), int(d[1]), d[2], d[3], d[4]
        sg = 1.0 if side == 0 else -1.0
        Fx, Fy, Mz = reduce_strip_lane_nb(lanes, q, d[12], width, nx)
        r[0], r[1], r[2] = d[5], d[6], d[7]
        f1, f2 = add_force_nb(r, N, Fx, Fy, Mz, ca, sg * sa, -sg * sa, ca, force, moment)
        slot = int(strips[j, 5])
        rec = patches[side, slot]
        rec[PF_NORMAL] += N
        rec[PF_CREEP_LONG] += Fx
        rec[PF_CREEP_LAT] += Fy
        rec[PF_Y] += -sg * f1
        rec[PF_Q] += f2
        rec[PF_MZ] += Mz
        rec[PF_X] += N * d[5]
        rec[PF_YC] += N * (d[6] + lateral)
        rec[PF_YW] += N * strips[j, 0]
        rec[PF_CREEPAGE_LONG] += N * d[8]
        rec[PF_CREEPAGE_LAT] += N * d[9]
        rec[PF_SPIN] += N * d[10]
        rec[PF_PENETRATION] = max(rec[PF_PENETRATION], d[11])
        rec[PF_A] = max(rec[PF_A], d[12])
        rec[PF_B] += 0.5 * width
        rec[PF_P0] = max(rec[PF_P0], d[13] * d[12])
        kin[side * z.shape[1] + slot, 0] += N * sa
        kin[side * z.shape[1] + slot, 1] += N * ca
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        for slot in range(z.shape[1]):
            rec = patches[side, slot]
            zf = z[side, slot]
            N = rec[PF_NORMAL]
            rec[PF_YR] = zf[TF_YR]  # the rail coordinate of the region's zone (output only)
            if N > 0.0:
                for f in (PF_X, PF_YC, PF_YW, PF_CREEPAGE_LONG, PF_CREEPAGE_LAT, PF_SPIN):
                    rec[f] /= N
                rec[PF_GAMMA] = math.atan2(kin[side * z.shape[1] + slot, 0], kin[side * z.shape[1] + slot, 1])
            else:  # no strip of the region in contact: the region's zone
                rec[PF_YC] = sg * zf[TF_YC]
                rec[PF_YW] = zf[TF_YW]
                rec[PF_GAMMA] = zf[TF_GAMMA]
                rec[PF_PENETRATION] = -zf[TF_GAP] * math.cos(zf[TF_GAMMA])


@njit(inline="always")
def contact_law(params, k, s, curvature, cant, lateral, vertical, A, v, w, force, moment, patches):
    """Wheel-rail forces of one wheelset from its contact table (compiled contact law).

    Signature of the contact-law interface of :mod:`railmodel.model.contact_object`.
    The normal contact is the material's (:class:`ContactMaterial`): a Hertz
    ellipse per zone (:func:`hertz_patches_nb`), or the Kik-Piotrowski
    pressure on the wheel's strips (:func:`strip_contact_nb`); the tangential
    contact is FASTSIM on every loaded patch or strip, their lanes marched
    side by side.

    Parameters
    ----------
    params : tuple
        From :func:`law_params`.
    k : int
        Wheelset index (unused: all wheelsets share the table).
    s : float
        Track position, m (selects the profile stations of the table).
    curvature, cant : float
        Track curvature (1/m) and cant (rad) at the foot point (unused: the
        pose is given in the canted track frame).
    lateral, vertical : float
        Wheelset centre in the canted track frame, m (left, up; ``vertical``
        is measured from the plane of the rail tops, ``r0`` when centred).
    A : ndarray (3, 3)
        Wheelset orientation in track axes (columns: wheelset axes).
    v, w : ndarray (3,)
        Velocity and angular velocity of the wheelset, track axes.
    force, moment : ndarray (3,)
        Output: resultant force of the rails on the wheelset and its moment
        about the wheelset centre, track axes, N and N m.
    patches : ndarray (2, 2, N_PATCH_FIELDS)
        Output per side and zone slot (:data:`PATCH_FIELDS`).
    """
    shift0, dshift, station, roll_t, height_t, zones_t, m, grid, z = params[:9]
    lanes, kin, points, which = params[10], params[11], params[12], params[13]
    r0, vmin = m[0], m[5]
    nx, ny = grid[0], grid[1]
    yaw = math.atan2(-A[0, 1], math.sqrt(A[1, 1] ** 2 + A[2, 1] ** 2))
    roll = math.atan2(A[2, 1], A[1, 1])
    height = vertical - r0
    roll0, height0 = table_point_nb(shift0, dshift, station, roll_t, height_t, zones_t, s, lateral, z)
    speed = max(abs(v[0]), vmin)
    for i in range(3):
        force[i] = 0.0
        moment[i] = 0.0
    if m[6] != 0.0 and s >= m[9]:
        strip_contact_nb(params, s, lateral, height, height0, roll, roll0, yaw, v, w, speed, force, moment, patches)
        return
    loaded = hertz_patches_nb(params, lateral, height, height0, roll, roll0, yaw, v, w, speed, vertical, patches)
    if loaded > 0:
        # FASTSIM for the wheelset's loaded patches at once: their strips march side by side (SIMD lanes)
        march_lanes_nb(lanes, nx, loaded * ny)
    for q in range(loaded):
        side, slot = which[q] // z.shape[1], which[q] % z.shape[1]
        Fx, Fy, Mz = reduce_lanes_nb(lanes, q * ny, kin[q, 1], kin[q, 2], kin[q, 0], nx, ny)
        patch_add_nb(side, points[q], kin[q], Fx, Fy, Mz, force, moment, patches[side, slot])


@njit(cache=True)
def train_contact_nb(params, s, lateral, vertical, A, v, w, force, moment, patches):
    """Wheel-rail forces of every wheelset of a train in one compiled call.

    Parameters
    ----------
    params : tuple
        From :func:`law_params`.
    s, lateral, vertical : ndarray (n,)
        Track position, lateral and vertical position of each wheelset centre, m.
    A : ndarray (n, 3, 3)
        Orientations in track axes.
    v, w : ndarray (n, 3)
        Velocities and angular velocities, track axes.
    force, moment : ndarray (n, 3)
        Output: resultant force of the rails on each wheelset and moment about its centre.
    patches : ndarray (n, 2, 2, N_PATCH_FIELDS)
        Output per wheelset, side, slot.
    """
    for k in range(s.size):
        contact_law(params, k, s[k], 0.0, 0.0, lateral[k], vertical[k], A[k], v[k], w[k],
                    force[k], moment[k], patches[k])


def wheelset_orientation(yaw, roll):
    """Orientation matrix ``Rx(roll) Rz(yaw)`` (columns: wheelset axes in track axes).

    Scalars give one (3, 3) matrix, arrays of angles a stack (..., 3, 3).
    """
    cy, sy, cr, sr = np.cos(yaw), np.sin(yaw), np.cos(roll), np.sin(roll)
    zero, one = np.zeros_like(cy), np.ones_like(cy)
    Rz = np.stack([cy, -sy, zero, sy, cy, zero, zero, zero, one], axis=-1).reshape(np.shape(cy) + (3, 3))
    Rx = np.stack([one, zero, zero, zero, cr, -sr, zero, sr, cr], axis=-1).reshape(np.shape(cr) + (3, 3))
    return Rx @ Rz


def evaluate_wheelset(pair, material, shift, yaw=0.0, speed=1.0, load=1e4, spin=None,
                      lateral_speed=0.0, max_zones=2):
    """Static check of one wheelset: contact points, loads and creep forces of both wheels.

    The roll follows from the rigid-wheelset constraint (both wheels touch,
    exact geometry with yaw, :func:`railmodel.contact.geometry.wheelset_contact`);
    each wheel is then pressed onto its rail by the vertical approach at which
    the vertical force of the rail on the wheel, normal and creep forces of
    all its zones together, equals ``load``. Creep forces follow from FASTSIM
    with the creepages of the wheelset's rigid motion (forward ``speed``,
    wheel spin, yaw, lateral speed).

    Parameters
    ----------
    pair : WheelRailPair
    material : ContactMaterial
    shift : float
        Lateral shift of the wheelset, m, positive left.
    yaw : float
        Yaw angle, rad, positive nose left.
    speed : float
        Forward speed V, m/s (> 0).
    load : float
        Vertical force on each wheel, N (> 0).
    spin : float, optional
        Wheel angular speed about the axle, rad/s; default ``V / r0`` (pure rolling
        on the nominal running circle).
    lateral_speed : float
        Lateral velocity of the wheelset, m/s.
    max_zones : int
        Zones per wheel (at most 2).

    Returns
    -------
    dict
        ``roll`` (rad), ``height`` (m, axle centre above the nominal
        running-circle plane), and per side ``"left"``/``"right"``: ``force``
        (3,) of the rails on the wheel, track axes, N; ``patches``: list of
        dicts with the fields :data:`PATCH_FIELDS` (SI units).
    """
    if speed <= 0 or load <= 0:
        raise RailmodelError(f"speed ({speed} m/s) and load ({load} N) must be positive")
    placed = place_pair(pair)
    geo = wheelset_contact(placed, shift, yaw, max_zones)
    roll, height = geo["roll"], geo["height"]
    r0 = pair.wheel_radius
    omega = speed / r0 if spin is None else spin
    Amat = wheelset_orientation(yaw, roll)
    v = np.array([speed, lateral_speed, 0.0])
    w = omega * Amat[:, 1]
    G, nu, mu = material.shear_modulus, material.poisson_ratio, material.friction
    kalker = kalker_rows_nb(nu)
    out = dict(roll=roll, height=height)
    for side, key in enumerate(("left", "right")):
        zones = geo[key]
        A_ = np.array([z["curvature_long"] for z in zones])
        B_ = np.maximum([z["curvature_lat"] for z in zones], 0.01)
        kk, ca, cb = hertz_constants(A_, B_, material.contact_modulus)
        gaps = np.array([z["gap"] for z in zones])
        cosg = np.cos([z["contact_angle"] for z in zones])

        sg = 1.0 if side == 0 else -1.0

        def wheel_forces(approach):
            """Force and moment of the rail on the wheel (track axes) and its patches."""
            force, moment = np.zeros(3), np.zeros(3)
            patches = []
            for z, gap, kz, caz, cbz, cg in zip(zones, gaps, kk, ca, cb, cosg):
                rec = np.zeros(N_PATCH_FIELDS)
                # contact point midway between rail and wheel surface; axle pressed down by the approach
                r = np.array([z["x_contact"], sg * z["y_contact"] - shift,
                              z["z_contact"] + 0.5 * (gap - approach) - (height - approach + r0)])
                rec[PF_X], rec[PF_YC] = r[0], sg * z["y_contact"]
                rec[PF_YW], rec[PF_YR], rec[PF_GAMMA] = z["y_wheel"], z["y_rail"], z["contact_angle"]
                patch_force_nb(side, (approach - gap) * cg, z["contact_angle"], r, kz, caz, cbz, v, w,
                               max(speed, material.min_speed), G, nu, kalker, mu, 0.0,
                               material.grid[0], material.grid[1], force, moment, rec)
                if rec[PF_NORMAL] > 0:
                    patches.append(dict(zip(PATCH_FIELDS, rec.tolist())))
            return force, moment, patches

        def excess(approach):
            return wheel_forces(approach)[0][2] - load

        hi = 1e-4
        while excess(hi) < 0:
            hi *= 2
            if hi > 0.05:
                raise RailmodelError(f"{key} wheel cannot carry {load} N within 50 mm approach")
        approach = brentq(excess, 0.0, hi, xtol=1e-13)
        force, moment, patches = wheel_forces(approach)
        out[key] = dict(force=force, approach=approach, patches=patches)
    return out
