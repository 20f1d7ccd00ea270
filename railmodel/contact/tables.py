"""Contact tables: rigid-wheelset contact geometry precomputed over lateral shift (and track position).

A table holds, for every station ``s`` along the track (one station for plain
track, several along a turnout whose rails change) and every lateral shift
``y`` of the wheelset on a uniform grid, the rigid-contact roll and axle
height (:func:`railmodel.contact.geometry.rigid_contact`, yaw 0) and, for each
wheel and each of two zone slots, the fields :data:`TABLE_FIELDS`. A slot is
a region of the wheel profile (:func:`railmodel.contact.geometry.region_zones`):
slot 0 the tread, slot 1 the flange, split at the flange root, each holding
the point of least gap in its region. The wheel does not change along the
track, so a slot holds the same part of the wheel at every shift and every
station, and the interpolation between stations never blends a tread
contact with a flange contact (or loses a contact that both stations have).
At run time (multi-Hertzian approach, e.g. Pombo,
Ambrosio & Silva 2007; Sichani, Enblom & Berg 2016) a zone's gap is the table
gap plus the wheelset's rigid motion away from the table state (see
:mod:`railmodel.contact.wheelset`); its penetration drives a
Hertz ellipse whose constants are stored in the table.

For the strip-wise (Kik-Piotrowski) normal contact the table also holds,
per station, shift and side, the vertical gap of each fixed strip of the
wheel at the rigid-contact state (:attr:`ContactTable.strip_gap`).

A slot whose region does not lie over the rail holds the gap
:data:`NO_CONTACT_GAP` and the nearest valid values of the other fields, so
that linear interpolation towards it never produces contact.

Tables are cached on disk as ``.npz`` files named by a SHA-256 hash of every
input (profiles' points, track and wheelset parameters, grid, contact
modulus, the package version and the code of the modules that build the
table), in ``$RAILMODEL_CACHE_DIR/contact_tables`` or
``~/.cache/railmodel/contact_tables``. A build shows a progress bar on a
terminal. The stations of a large table are built in parallel, one process
per processor (``$RAILMODEL_TABLE_WORKERS`` sets the number): the study's
27-station turnout table takes about 20 s on 2 cores (docs/performance.md).

References
----------
.. [1] J. Pombo, J. Ambrosio, M. Silva, "A new wheel-rail contact model for
   railway dynamics", Vehicle System Dynamics 45 (2007) 165-189.
.. [2] M. Sh. Sichani, R. Enblom, M. Berg, "An alternative to FASTSIM for
   tangential solution of the wheel-rail contact", VSD 54 (2016) 748-764.
.. [3] EN 15302:2021, Railway applications - Method for determining the
   equivalent conicity (harmonic linearisation of the rolling radius difference).
"""

import hashlib
import multiprocessing
import os
import sys
import types
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np
from numba import njit
from tqdm import tqdm

import railmodel
import railmodel.contact.geometry as geometry  # the modules, not the package (no import cycle)
import railmodel.contact.hertz as hertz
from railmodel.contact.geometry import (ContactGeometryError, place_pair, region_zones, rigid_contact, side_poses,
                                        strip_gaps, wheel_strips)
from railmodel.contact.hertz import hertz_constants
from railmodel.files import atomic_path, cache_root, code_of

#: fields per zone slot, last axis of :attr:`ContactTable.zones`
TABLE_FIELDS = (
    "gap",  # vertical gap at the rigid-contact state, m (0 for the touching zone)
    "y_contact",  # lateral position in the side frame, m
    "z_contact",  # height of the contact point in the side frame, m
    "y_rail",  # contact point in the rail profile's own lateral coordinate, m
    "y_wheel",  # contact point in the wheel profile's own lateral coordinate, m
    "contact_angle",  # rad, positive towards the flange
    "rolling_radius",  # m
    "curvature_long",  # A, 1/m
    "curvature_lat",  # B, 1/m
    "hertz_k",  # Hertz stiffness, N/m^1.5
    "hertz_ca",  # a = ca sqrt(delta), m^0.5
    "hertz_cb",  # b = cb sqrt(delta), m^0.5
)
FIELD = {name: i for i, name in enumerate(TABLE_FIELDS)}

#: gap of an empty zone slot, m (larger than any approach)
NO_CONTACT_GAP = 0.01
#: smallest lateral relative curvature B used for a Hertz ellipse, 1/m: nearly
#: conformal zones (flange root) are given this, i.e. a lateral radius of 50 m
MIN_CURVATURE = 0.01


@dataclass(frozen=True)
class ContactTable:
    """Contact parameters of a wheelset over lateral shift and track position.

    Attributes
    ----------
    shift : ndarray, shape (ny,)
        Lateral shifts of the wheelset, m, uniform, positive left.
    station : ndarray, shape (ns,)
        Track positions of the profile stations, m, increasing.
    roll, height : ndarray, shape (ns, ny)
        Rigid-contact roll (rad) and axle height above the nominal
        running-circle plane (m).
    zones : ndarray, shape (ns, ny, 2, 2, len(TABLE_FIELDS))
        Per station, shift, side (0 left, 1 right, side frames), slot (a
        region of the wheel, module docstring): the fields :data:`TABLE_FIELDS`.
    wheel_radius : float
        Nominal rolling radius, m.
    E_star : float
        Contact modulus the Hertz constants were computed with, Pa.
    description : str
        Profiles and parameters the table was built for.
    strips : ndarray, shape (n, len(STRIP_FIELDS))
        The wheel's strips (:func:`railmodel.contact.geometry.wheel_strips`),
        the same on both wheels.
    strip_gap : ndarray, shape (ns, ny, 2, n)
        Per station, shift and side: the vertical gap of each strip at the
        rigid-contact state, m (:data:`NO_CONTACT_GAP` where the strip is not
        over the rail), for the strip-wise normal contact
        (:mod:`railmodel.contact.kik_piotrowski`).
    """

    shift: np.ndarray
    station: np.ndarray
    roll: np.ndarray
    height: np.ndarray
    zones: np.ndarray
    wheel_radius: float
    E_star: float
    description: str
    strips: np.ndarray
    strip_gap: np.ndarray

    def field(self, name):
        """One field of every zone: array (ns, ny, 2, 2)."""
        return self.zones[..., FIELD[name]]

    def kernel_arrays(self):
        """The arrays the compiled kernels take: shift0, dshift, station, roll, height, zones."""
        return (
            float(self.shift[0]), float(self.shift[1] - self.shift[0]),
            np.ascontiguousarray(self.station), np.ascontiguousarray(self.roll),
            np.ascontiguousarray(self.height), np.ascontiguousarray(self.zones),
        )

    def strip_arrays(self):
        """The strip arrays the compiled kernels take: strips, strip_gap."""
        return np.ascontiguousarray(self.strips), np.ascontiguousarray(self.strip_gap)


def _fill_empty(zones):
    """Empty slots: gap NO_CONTACT_GAP, other fields from the nearest valid shift (or the other slot)."""
    ns, ny = zones.shape[:2]
    for s in range(ns):
        for side in range(2):
            for slot in range(2):
                block = zones[s, :, side, slot, :]
                valid = np.isfinite(block[:, FIELD["gap"]])
                if not valid.any():
                    block[:] = zones[s, :, side, 1 - slot, :]
                    block[:, FIELD["gap"]] = NO_CONTACT_GAP
                    continue
                iv = np.nonzero(valid)[0]
                nearest = iv[np.abs(np.arange(ny)[:, None] - iv[None, :]).argmin(axis=1)]
                block[~valid] = block[nearest[~valid]]
                block[~valid, FIELD["gap"]] = NO_CONTACT_GAP


def _hash(pairs, stations, shift, E_star):
    h = hashlib.sha256()
    for pair in pairs:
        h.update(pair.key())
    h.update(np.asarray(stations, float).tobytes())
    h.update(np.asarray(shift, float).tobytes())
    h.update(np.float64(E_star).tobytes())
    # the code that builds a table is an input too: a change to it never reads a stale table
    h.update(railmodel.__version__.encode())
    for module in (geometry, hertz, sys.modules[__name__]):
        h.update(code_of(module))
    return h.hexdigest()[:24]


def cache_dir():
    """Directory of the contact-table cache (under :func:`railmodel.files.cache_root`)."""
    return cache_root() / "contact_tables"


def build_contact_table(pairs, stations=None, shift_max=0.015, shift_step=1e-4,
                        E_star=None, cache=True):
    """Build (or load from the cache) the contact table of a wheelset over shift and stations.

    Parameters
    ----------
    pairs : WheelRailPair or sequence of WheelRailPair
        The wheel on the rails at each station (one pair for plain track).
    stations : array_like, optional
        Track positions of the pairs, m, increasing (default ``[0]``).
    shift_max : float
        Table covers lateral shifts ``-shift_max ... shift_max``, m. Shifts at
        which the rigid wheelset finds no contact (climbed over the rail) end
        the table on that side.
    shift_step : float
        Step of the shift grid, m.
    E_star : float
        Contact modulus for the Hertz constants, Pa (default steel-steel,
        E = 210 GPa, nu = 0.28: 1.14e11 Pa).
    cache : bool
        Read and write the on-disk cache.

    Returns
    -------
    ContactTable
    """
    from railmodel.contact.geometry import WheelRailPair

    if isinstance(pairs, WheelRailPair):
        pairs = [pairs]
    pairs = list(pairs)
    stations = np.asarray([0.0] if stations is None else stations, dtype=float)
    if stations.shape != (len(pairs),) or np.any(np.diff(stations) <= 0):
        raise ContactGeometryError(
            f"contact table: need one increasing station position per wheel-rail pair, got "
            f"{len(pairs)} pairs and stations {stations.tolist()}"
        )
    if E_star is None:
        E_star = 210e9 / (2 * (1 - 0.28**2))
    n = int(round(shift_max / shift_step))
    shift = np.arange(-n, n + 1) * shift_step
    key = _hash(pairs, stations, shift, E_star)
    path = cache_dir() / f"{key}.npz"
    if cache and path.is_file():
        with np.load(path, allow_pickle=False) as f:
            return ContactTable(
                f["shift"], f["station"], f["roll"], f["height"], f["zones"],
                float(f["wheel_radius"]), float(f["E_star"]), str(f["description"]), f["strips"], f["strip_gap"],
            )
    ns, ny = len(pairs), len(shift)
    strips = wheel_strips(place_pair(pairs[0])[0])  # the wheel is the same at every station
    roll = np.empty((ns, ny))
    height = np.empty((ns, ny))
    zones = np.empty((ns, ny, 2, 2, len(TABLE_FIELDS)))
    strip_gap = np.empty((ns, ny, 2, len(strips)))
    centre = n
    with tqdm(total=ns * ny, desc=f"contact table, {ns} station{'s' if ns > 1 else ''}", unit="pose",
              leave=False, disable=None) as bar:  # shown on a terminal only
        for s, station in _stations(pairs, shift, strips):
            roll[s], height[s], zones[s], strip_gap[s] = station
            bar.update(ny)
            if not np.isfinite(roll[s, centre]):
                raise ContactGeometryError(
                    f"contact table: the centred wheelset finds no contact at station {stations[s]} m"
                )
    ok = np.all(np.isfinite(roll), axis=0)
    # the contiguous range around the centre where every station has contact,
    # kept symmetric so that mirrored states stay mirrored
    lo = centre - np.argmin(ok[centre::-1]) + 1 if not ok[: centre + 1].all() else 0
    hi = centre + np.argmin(ok[centre:]) if not ok[centre:].all() else ny
    half = min(centre - lo, hi - 1 - centre)
    cut = slice(centre - half, centre + half + 1)
    shift, roll, height, zones = shift[cut], roll[:, cut], height[:, cut], zones[:, cut]
    strip_gap = np.where(np.isfinite(strip_gap[:, cut]), strip_gap[:, cut], NO_CONTACT_GAP)
    _fill_empty(zones)
    zones[..., FIELD["curvature_lat"]] = np.maximum(zones[..., FIELD["curvature_lat"]], MIN_CURVATURE)
    k, ca, cb = hertz_constants(zones[..., FIELD["curvature_long"]],
                                zones[..., FIELD["curvature_lat"]], E_star)
    zones[..., FIELD["hertz_k"]], zones[..., FIELD["hertz_ca"]], zones[..., FIELD["hertz_cb"]] = k, ca, cb
    p0 = pairs[0]
    description = (
        f"wheel {p0.wheel.name} on rails {', '.join(sorted({p.rail.name for p in pairs}))}, "
        f"{f'1:{1 / p0.inclination:g}' if p0.inclination > 0 else 'upright'}, gauge {p0.gauge * 1e3:.1f} mm, flange back "
        f"{p0.flange_back * 1e3:.1f} mm, r0 {p0.wheel_radius * 1e3:.1f} mm"
    )
    table = ContactTable(shift, stations, roll, height, zones, p0.wheel_radius, float(E_star), description,
                         strips, strip_gap)
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp, open(tmp, "wb") as f:  # a file object: savez adds no suffix
            np.savez(f, shift=shift, station=stations, roll=roll, height=height, zones=zones,
                     wheel_radius=p0.wheel_radius, E_star=E_star, description=description, strips=strips,
                     strip_gap=strip_gap)
    return table


def _station(pair, shift, strips):
    """Roll, height (ny,), zone fields (ny, 2, 2, fields) and strip gaps (ny, 2, strips) of one station.

    NaN where the wheelset finds no contact.
    """
    ny = len(shift)
    roll = np.full(ny, np.nan)
    height = np.full(ny, np.nan)
    zones = np.full((ny, 2, 2, len(TABLE_FIELDS)), np.nan)
    strip_gap = np.full((ny, 2, len(strips)), np.nan)
    placed = place_pair(pair)
    for i, y in enumerate(shift):
        # the roll of the previous shifts, extrapolated, starts the search
        guess = (2 * roll[i - 1] - roll[i - 2] if i > 1 and np.isfinite(roll[i - 2]) else
                 roll[i - 1] if i > 0 and np.isfinite(roll[i - 1]) else None)
        try:
            r, h = rigid_contact(placed, y, 0.0, roll_guess=guess)
            poses = side_poses(y, 0.0, r)
            sides = [region_zones(placed[side], *pose, h) for side, pose in enumerate(poses)]
        except ContactGeometryError:
            continue
        roll[i], height[i] = r, h
        for side, (s, _, r_side) in enumerate(poses):
            strip_gap[i, side] = strip_gaps(placed[side], strips, s, r_side, h)
        for side, both in enumerate(sides):
            for slot, zone in enumerate(both):
                if zone is not None:
                    zones[i, side, slot, :9] = [zone[name] for name in TABLE_FIELDS[:9]]
    return roll, height, zones, strip_gap


#: a table of at least this many poses (about 2 ms each) is built on all the processors the machine offers
PARALLEL_POSES = 2000


def table_workers():
    """Processes that build a large contact table: ``$RAILMODEL_TABLE_WORKERS``, or one per processor offered."""
    value = os.environ.get("RAILMODEL_TABLE_WORKERS")
    if value is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if not value.strip().isdigit() or int(value) < 1:
        raise ContactGeometryError(f"environment variable RAILMODEL_TABLE_WORKERS = {value!r}: expected a "
                                   f"whole number of processes >= 1")
    return int(value)


def _stations(pairs, shift, strips):
    """``(index, _station(pair, shift, strips))`` for every station, in the order they finish.

    The stations are independent. A large table spreads them over
    :func:`table_workers` processes; the result does not depend on it. Not in
    a daemonic process (a sweep's worker), which may not start processes.
    """
    workers = min(len(pairs), table_workers())
    if workers < 2 or len(pairs) * len(shift) < PARALLEL_POSES or multiprocessing.current_process().daemon:
        for s, pair in enumerate(pairs):
            yield s, _station(pair, shift, strips)
        return
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        # a spawned worker imports the caller's __main__ unless told otherwise: it needs railmodel
        # only, and the caller's script may have no main guard (its top level would run again)
        main = sys.modules["__main__"]
        sys.modules["__main__"] = types.ModuleType("__main__")
        try:
            futures = {pool.submit(_station, pair, shift, strips): s for s, pair in enumerate(pairs)}
        finally:
            sys.modules["__main__"] = main
        for future in as_completed(futures):
            yield futures[future], future.result()


@njit(inline="always")
def table_weights_nb(station, ny, shift0, dshift, s, y):
    """Bilinear weights of a table at track position ``s`` (stations, clamped at the ends) and shift ``y``
    (uniform grid, clamped at the table's limits): ``i0, i1, j0, c00, c01, c10, c11``, the stations, the
    first shift and the weights of (i0, j0), (i0, j0 + 1), (i1, j0), (i1, j0 + 1)."""
    ns = station.size
    if ns == 1 or s <= station[0]:
        i0, ts = 0, 0.0
    elif s >= station[ns - 1]:
        i0, ts = ns - 1, 0.0
    else:
        i0 = np.searchsorted(station, s) - 1
        ts = (s - station[i0]) / (station[i0 + 1] - station[i0])
    i1 = min(i0 + 1, ns - 1)
    u = (y - shift0) / dshift
    if u < 0.0:
        u = 0.0
    elif u > ny - 1:
        u = ny - 1.0
    j0 = min(int(u), ny - 2)
    ty = u - j0
    return i0, i1, j0, (1.0 - ts) * (1.0 - ty), (1.0 - ts) * ty, ts * (1.0 - ty), ts * ty


@njit(cache=True)
def table_point_nb(shift0, dshift, station, roll, height, zones, s, y, out):
    """Interpolate a contact table at one track position and lateral shift (compiled kernel).

    Bilinear in track position ``s`` and lateral shift ``y`` (:func:`table_weights_nb`).

    Parameters
    ----------
    shift0, dshift : float
        First shift of the table and its step, m.
    station, roll, height, zones : ndarray
        The table arrays (:meth:`ContactTable.kernel_arrays`).
    s, y : float
        Track position (m) and lateral shift (m) of the wheelset.
    out : ndarray, shape (2, 2, nfield)
        Output: interpolated zone fields.

    Returns
    -------
    roll, height : float
        Rigid-contact roll (rad) and axle height (m).
    """
    i0, i1, j0, c00, c01, c10, c11 = table_weights_nb(station, roll.shape[1], shift0, dshift, s, y)
    roll_i = (c00 * roll[i0, j0] + c01 * roll[i0, j0 + 1]
              + c10 * roll[i1, j0] + c11 * roll[i1, j0 + 1])
    height_i = (c00 * height[i0, j0] + c01 * height[i0, j0 + 1]
                + c10 * height[i1, j0] + c11 * height[i1, j0 + 1])
    # slot by slot: a slot is one region of the wheel at every shift and station
    for side in range(2):
        for slot in range(zones.shape[3]):
            for f in range(zones.shape[4]):
                out[side, slot, f] = (
                    c00 * zones[i0, j0, side, slot, f] + c01 * zones[i0, j0 + 1, side, slot, f]
                    + c10 * zones[i1, j0, side, slot, f] + c11 * zones[i1, j0 + 1, side, slot, f]
                )
    return roll_i, height_i


@njit(cache=True)
def interpolate_table_nb(shift0, dshift, station, roll, height, zones, s, y, out_roll,
                         out_height, out_zones):
    """:func:`table_point_nb` for many wheelsets (compiled kernel).

    Parameters
    ----------
    shift0, dshift, station, roll, height, zones
        As :func:`table_point_nb`.
    s, y : ndarray, shape (n,)
        Track positions and lateral shifts, m.
    out_roll, out_height : ndarray, shape (n,)
        Output: rigid-contact roll (rad) and axle height (m).
    out_zones : ndarray, shape (n, 2, 2, nfield)
        Output: interpolated zone fields.
    """
    for w in range(s.size):
        out_roll[w], out_height[w] = table_point_nb(shift0, dshift, station, roll, height, zones,
                                                    s[w], y[w], out_zones[w])


def interpolate_table(table, y, s=0.0):
    """Interpolate a contact table (array interface of :func:`interpolate_table_nb`).

    Parameters
    ----------
    table : ContactTable
    y : array_like
        Lateral shifts, m.
    s : array_like
        Track positions, m (broadcast against ``y``).

    Returns
    -------
    roll, height : ndarray
        Rigid-contact roll (rad) and axle height (m).
    zones : ndarray, shape (n, 2, 2, nfield)
    """
    y, s = np.broadcast_arrays(np.atleast_1d(np.asarray(y, float)), np.asarray(s, float))
    y, s = np.array(y.ravel()), np.array(s.ravel())
    roll, height = np.empty(y.size), np.empty(y.size)
    zones = np.empty((y.size, 2, table.zones.shape[3], len(TABLE_FIELDS)))
    interpolate_table_nb(*table.kernel_arrays(), s, y, roll, height, zones)
    return roll, height, zones


def rolling_radius_difference(table, station=0):
    """Rolling-radius difference of the touching zones over lateral shift.

    Parameters
    ----------
    table : ContactTable
    station : int
        Station index.

    Returns
    -------
    shift : ndarray
        Lateral shifts, m.
    delta_r : ndarray
        ``r_left - r_right`` of the zones in contact (gap 0; the larger radius
        if both zones of a wheel touch), m.
    """
    z = table.zones[station]
    touching = z[..., FIELD["gap"]] <= 1e-7
    r = np.where(touching, z[..., FIELD["rolling_radius"]], -np.inf).max(axis=2)
    return table.shift.copy(), r[:, 0] - r[:, 1]


def equivalent_conicity(shift, delta_r, amplitude):
    """Equivalent conicity by harmonic linearisation of the rolling-radius difference.

    For a sinusoidal lateral motion ``y = A sin(theta)`` the first harmonic of
    ``delta_r(y)`` is ``2 tan(gamma_e) A sin(theta)``:

        tan(gamma_e) = 1 / (2 pi A) int_0^{2 pi} delta_r(A sin theta) sin theta d theta

    (EN 15302:2021 defines the equivalent conicity by this linearisation of
    the wheelset's kinematic motion; the harmonic solution is one of its
    accepted methods).

    Parameters
    ----------
    shift, delta_r : array_like
        Rolling-radius difference ``r_left - r_right`` (m) over lateral shift (m).
    amplitude : float or array_like
        Amplitudes ``A`` of the lateral motion, m, inside the shift range.

    Returns
    -------
    tan_gamma_e : float or ndarray
        Equivalent conicity, -.
    """
    amplitude = np.asarray(amplitude, dtype=float)
    if np.any(amplitude <= 0) or np.any(amplitude > np.max(np.abs(shift))):
        raise ContactGeometryError(
            f"equivalent conicity: amplitudes must lie in (0, {np.max(np.abs(shift)) * 1e3:.1f}] mm"
        )
    theta = (np.arange(2048) + 0.5) * (2 * np.pi / 2048)
    A = amplitude[..., None]
    dr = np.interp(A * np.sin(theta), shift, delta_r)
    return (dr * np.sin(theta)).mean(axis=-1) / A[..., 0]


def turnout_contact_table(wheel, stations, switch_start=0.0, outer_side="left", plain_rail=None,
                          plain_margin=0.25, plain_after_switch=True, **pair_parameters):
    """Contact table of a wheelset through a switch: rails varying along the track.

    Parameters
    ----------
    wheel : Profile
        Wheel profile.
    stations : list of (float, Profile)
        Switch rail profiles (combined running surface of blade and stock rail
        of the route's outer rail) at distances from the blade tip, m, as
        :func:`railmodel.profiles.switch.load_switch` returns them.
    switch_start : float
        Track position of the blade tip, m; table stations are ``switch_start + s``.
    outer_side : {"left", "right"}
        Side of the switch rail: the outer rail of the diverging route (left
        for a turnout diverging to the right).
    plain_rail : Profile, optional
        The other rail and the rail before the tip and after the last station
        (default 60E1).
    plain_margin : float
        Plain-rail stations are added this far before the tip and after the
        last station, m, so that the table holds plain track outside the switch.
    plain_after_switch : bool
        False: no plain station after the switch; the last switch profile
        holds on along the rest of the route (closure rails worn like the
        switch end).
    **pair_parameters
        Track and wheelset parameters of :class:`WheelRailPair` (inclination,
        gauge, flange_back, wheel_radius, ...), and ``shift_max``,
        ``shift_step``, ``E_star``, ``cache`` of :func:`build_contact_table`.

    Returns
    -------
    ContactTable
    """
    from railmodel.contact.geometry import WheelRailPair
    from railmodel.profiles import load_profile

    if outer_side not in ("left", "right"):
        raise ContactGeometryError(f"outer_side must be 'left' or 'right', got {outer_side!r}")
    plain = plain_rail if plain_rail is not None else load_profile("60E1")
    table_keys = ("shift_max", "shift_step", "E_star", "cache")
    table_args = {k: pair_parameters.pop(k) for k in table_keys if k in pair_parameters}

    def pair(rail):
        left, right = (rail, plain) if outer_side == "left" else (plain, rail)
        return WheelRailPair(wheel, left, right, **pair_parameters)

    s = [switch_start - plain_margin] + [switch_start + si for si, _ in stations]
    pairs = [pair(plain)] + [pair(p) for _, p in stations]
    if plain_after_switch:
        s.append(s[-1] + plain_margin)
        pairs.append(pair(plain))
    return build_contact_table(pairs, s, **table_args)


def equivalent_conicity_kinematic(shift, delta_r, amplitude, half_distance=0.75, wheel_radius=0.46):
    """Equivalent conicity from the wavelength of the nonlinear kinematic motion (EN 15302, Annex B).

    The wheelset's kinematic (Klingel) motion over travelled distance x obeys
    ``dy/dx = psi``, ``dpsi/dx = -delta_r(y) / (2 e r0)``; its first
    integral ``psi^2 = (S(A) - S(y)) / (e r0)``, ``S(y) = int_0^y delta_r``,
    gives the half wavelength ``X = int_{-A}^{A} dy / psi`` (evaluated with
    ``y = A sin(theta)``, which removes the turning-point singularities), and
    Klingel's formula ``L = 2 pi sqrt(e r0 / tan(gamma_e))`` turned round:
    ``tan(gamma_e) = e r0 (2 pi / L)^2``, ``L = 2 X``.

    Parameters
    ----------
    shift, delta_r : array_like
        Rolling-radius difference (m) over lateral shift (m), odd in the shift.
    amplitude : float or array_like
        Amplitudes ``A`` of the lateral motion, m.
    half_distance : float
        Half the lateral distance ``e`` between the contact points, m.
    wheel_radius : float
        Nominal rolling radius ``r0``, m.

    Returns
    -------
    tan_gamma_e : float or ndarray

    References
    ----------
    EN 15302:2021, Annex B (integration of the nonlinear differential equation).
    """
    amplitude = np.asarray(amplitude, dtype=float)
    if np.any(amplitude <= 0) or np.any(amplitude > np.max(np.abs(shift))):
        raise ContactGeometryError(
            f"equivalent conicity: amplitudes must lie in (0, {np.max(np.abs(shift)) * 1e3:.1f}] mm"
        )
    shift, delta_r = np.asarray(shift, float), np.asarray(delta_r, float)
    S = np.concatenate([[0.0], np.cumsum(0.5 * (delta_r[1:] + delta_r[:-1]) * np.diff(shift))])
    S -= np.interp(0.0, shift, S)
    theta = (np.arange(4096) + 0.5) * (np.pi / 4096) - np.pi / 2
    A = amplitude[..., None]
    y = A * np.sin(theta)
    drop = np.interp(A, shift, S) - np.interp(y, shift, S)  # S(A) - S(y) > 0
    psi = np.sqrt(np.clip(drop, 1e-30, None) / (half_distance * wheel_radius))
    X = np.sum(A * np.cos(theta) / psi, axis=-1) * (np.pi / 4096)
    return half_distance * wheel_radius * (np.pi / X) ** 2
