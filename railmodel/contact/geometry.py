"""Wheel-rail contact geometry of a rigid wheelset on a rail pair, with two-point contact.

Frames and sign conventions
---------------------------
Track axes (x, y, z) are right-handed: x in the direction of travel, z up, so
y points to the *left*. The wheelset pose is its lateral shift ``y`` (m,
positive to the left), its yaw ``psi`` (rad, rotation about z, positive turns
the nose to the left), its roll ``phi`` (rad, rotation about x, positive lifts
the left wheel) and the height ``h`` of its axle centre above the plane of the
nominal running circles (m). The orientation is ``R = Rx(phi) Rz(psi)``.

Each side is computed in a *side frame* (Y, Z): Y lateral from the track
centre towards that side's field side, Z up. The left side frame is the track
frame; the right one is its mirror image, in which the pose reads
``(-y, -psi, -phi)``. Profiles follow :mod:`railmodel.profiles.profile`
(lateral coordinate positive to the field side, z up), so a profile's own
lateral axis is parallel to Y on both sides.

Placement of the profiles (EN 13848-1 / EN 13715 definitions)
-------------------------------------------------------------
- rail: turned by ``atan(inclination)`` about its origin so that its head
  faces the track centre, then shifted laterally so that its gauge point (the
  innermost point of the head ``gauge_depth`` = 14 mm below the top of the
  inclined rail) lies at ``Y = gauge / 2``;
- wheel: its taping line (profile ``y = 0``) sits ``flange_back / 2 +
  taping_line`` from the wheelset centre (0.680 + 0.070 = 0.750 m for S1002
  at 1360 mm), rolling radius there ``wheel_radius``.

Contact search
--------------
The gap function is the vertical distance between the wheel's silhouette seen
along x and the rail, on a common lateral grid. Its local minima, merged into
distinct zones when the gap between them does not rise by more than
``zone_separation``, are the contact points; at most ``max_zones`` zones with
a gap below ``max_gap`` are kept, tread-side first. The contact tables take
instead one zone per region of the wheel profile (:func:`region_zones`), so
that their zones correspond from one pose and one rail to the next.

Yaw is included exactly through the silhouette of the yawed wheel (a surface
of revolution): a profile point with slope ``dz/dy`` is seen where its normal
is perpendicular to x, i.e. at the circumferential angle ``theta`` with
``sin(theta) = dz/dy tan(psi)``. This gives the contact point lead
``x = -a sin(psi) + r sin(theta) cos(psi)`` (``r tan(gamma) psi`` ahead of the
wheel's centre plane in flange contact, Wickens 2003, sec. 2.3) and the
second-order changes of contact position and gap.

References
----------
.. [1] EN 13715:2020, Railway applications - Wheelsets and bogies - Wheels - Tread profile.
.. [2] EN 13848-1:2019, Track geometry quality, part 1 (gauge measured 14 mm below top of rail).
.. [3] Shabana, Zaazaa, Sugiyama, Railroad Vehicle Dynamics: A Computational
   Approach, CRC Press 2008, ch. 5 (contact geometry, gap function, two-point contact).
.. [4] Wickens, Fundamentals of Rail Vehicle Dynamics, Swets & Zeitlinger 2003, ch. 2.
.. [5] Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, CRC 2006, ch. 4
   (Shackleton & Iwnicki, contact geometry; curvatures of the contact).
"""

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.interpolate import UnivariateSpline
from scipy.optimize import brentq

from railmodel.errors import RailmodelError
from railmodel.profiles import incline

#: names of the fields of one contact zone, in the order of :func:`zone_array`
ZONE_FIELDS = (
    "gap",  # vertical gap wheel - rail, m (negative = overlap)
    "y_contact",  # lateral position in the side frame Y, m
    "z_contact",  # height of the contact point in the side frame, m
    "x_contact",  # longitudinal lead of the contact point ahead of the axle, m
    "y_rail",  # contact point in the rail profile's own lateral coordinate, m
    "y_wheel",  # contact point in the wheel profile's own lateral coordinate, m
    "contact_angle",  # angle of the common tangent, rad, positive towards the flange
    "rolling_radius",  # distance from the contact point to the wheel axis, m
    "curvature_long",  # A: half the relative curvature in rolling direction, 1/m
    "curvature_lat",  # B: half the relative curvature across, 1/m
)


class ContactGeometryError(RailmodelError):
    """The wheel and rail profiles do not meet for the requested wheelset pose."""


@dataclass(frozen=True)
class SmoothProfile:
    """A profile as a smoothing cubic spline ``z(y)`` with its derivatives.

    Parameters
    ----------
    profile : railmodel.profiles.Profile
    smoothing : float
        rms deviation allowed between the spline and the points, m. It smooths
        the second derivative (curvature) of measured or tabulated profiles.
    """

    profile: object
    smoothing: float = 2e-6
    spline: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        p = self.profile
        spline = UnivariateSpline(p.y, p.z, k=3, s=len(p.y) * self.smoothing**2)
        object.__setattr__(self, "spline", spline)

    @property
    def ymin(self):
        return float(self.profile.y[0])

    @property
    def ymax(self):
        return float(self.profile.y[-1])

    def __call__(self, y, nu=0):
        """Height (``nu=0``), slope (1) or second derivative (2) at ``y`` (m)."""
        return self.spline(y, nu)

    def curvature(self, y):
        """Curvature ``z'' / (1 + z'^2)^1.5`` of the profile at ``y``, 1/m (positive: concave up)."""
        d1, d2 = self.spline(y, 1), self.spline(y, 2)
        return d2 / (1.0 + d1 * d1) ** 1.5

    def local(self, y):
        """Height (m), slope (-) and curvature (1/m, as :meth:`curvature`) at one point ``y`` (m)."""
        if self.ymin <= y <= self.ymax:  # one evaluation of all derivatives (inside the knots only)
            z, d1, d2, _ = self.spline.derivatives(y)
        else:
            z, d1, d2 = (self.spline(y, nu) for nu in range(3))
        return float(z), float(d1), float(d2 / (1.0 + d1 * d1) ** 1.5)


@dataclass(frozen=True)
class WheelRailPair:
    """A wheelset's wheel profile on a track's rail profile, with the track parameters.

    Parameters
    ----------
    wheel, rail : railmodel.profiles.Profile
        Profiles of the wheels and of the left rail (the right wheel is the
        mirror image of the left one).
    rail_right : railmodel.profiles.Profile, optional
        Profile of the right rail in its own (mirrored) frame, when it differs
        from the left one (turnouts); default: the same as ``rail``.
    inclination : float
        Rail inclination as a slope, the tangent of its angle (0.025 for 1:40),
        as the track files give it; ``0`` for upright rails.
    gauge : float
        Track gauge, m, between the gauge points ``gauge_depth`` below the top of rail.
    gauge_depth : float
        Depth of the gauge points below the top of rail, m (14 mm, EN 13848-1).
    flange_back : float
        Distance between the inner faces (backs) of the flanges, m.
    wheel_radius : float
        Nominal rolling radius ``r0`` at the taping line, m.
    taping_line : float
        Distance of the taping line (wheel profile ``y = 0``) from the flange back, m
        (70 mm for S1002, EN 13715).
    smoothing : float
        Spline smoothing of both profiles, m rms (see :class:`SmoothProfile`).
    grid_step : float
        Step of the lateral grid on which the gap function is searched, m.
    zone_separation : float
        Two local minima of the gap form distinct contact zones only if the gap
        rises between them by more than this, m.
    max_gap : float
        Zones whose gap exceeds this at the rigid contact position are ignored, m.
    flange_root : float
        Wheel profile coordinate where the flange region begins, m (the end
        of S1002's tread section at ``y = -26`` mm, EN 13715 / UIC 510-2):
        :func:`region_zones` seeks one zone on each side of it.
    """

    wheel: object
    rail: object
    rail_right: object = None
    inclination: float = 0.025
    gauge: float = 1.435
    gauge_depth: float = 0.014
    flange_back: float = 1.360
    wheel_radius: float = 0.46
    taping_line: float = 0.070
    smoothing: float = 2e-6
    grid_step: float = 5e-5
    zone_separation: float = 1e-5
    max_gap: float = 5e-3
    flange_root: float = -0.026

    def __post_init__(self):
        if self.rail_right is None:
            object.__setattr__(self, "rail_right", self.rail)
        if self.wheel.kind != "wheel" or self.rail.kind != "rail" or self.rail_right.kind != "rail":
            raise ContactGeometryError(
                f"WheelRailPair needs a wheel and a rail profile, got {self.wheel.kind!r} "
                f"({self.wheel.name}) and {self.rail.kind!r} ({self.rail.name})"
            )
        checks = {
            "inclination": self.inclination >= 0,
            "gauge": 1.0 < self.gauge < 2.0,
            "flange_back": 0.9 < self.flange_back < self.gauge,
            "wheel_radius": 0.2 < self.wheel_radius < 0.8,
        }
        for name, ok in checks.items():
            if not ok:
                raise ContactGeometryError(
                    f"{name} = {getattr(self, name)!r} is outside the range of a real wheelset/track (SI units, m)"
                )

    def key(self):
        """Everything that determines the geometry, for cache keys."""
        fields = (
            self.inclination, self.gauge, self.gauge_depth, self.flange_back,
            self.wheel_radius, self.taping_line, self.smoothing, self.grid_step,
            self.zone_separation, self.max_gap, self.flange_root,
        )
        return (
            self.wheel.y.tobytes() + self.wheel.z.tobytes()
            + self.rail.y.tobytes() + self.rail.z.tobytes()
            + self.rail_right.y.tobytes() + self.rail_right.z.tobytes()
            + np.asarray(fields, dtype=float).tobytes()
        )


@dataclass(frozen=True)
class PlacedSide:
    """One wheel and its rail with the splines fitted and the rail placed in the side frame."""

    pair: object  # the WheelRailPair
    wheel: SmoothProfile
    rail: SmoothProfile  # of the inclined rail
    rail_angle: float  # rotation of the rail towards the track centre, rad
    rail_offset: float  # Y of the rail profile origin after inclination, m
    wheel_offset: float  # Y of the taping line of the centred wheelset, m
    wheel_y: np.ndarray  # dense grid of wheel profile coordinates, m
    wheel_z: np.ndarray  # wheel profile height on wheel_y, m
    wheel_dz: np.ndarray  # wheel profile slope on wheel_y, -
    rail_Y: np.ndarray  # rail surface in the side frame: Y, m
    rail_Z: np.ndarray  # rail surface in the side frame: Z, m
    rail_y: np.ndarray  # rail profile coordinate of each rail_Y point, m


def _place_rail(pair, rail_profile, wheel):
    """Incline one rail and put its gauge point at ``Y = gauge / 2``."""
    alpha = np.arctan(pair.inclination)
    inclined = incline(rail_profile, pair.inclination)
    rail = SmoothProfile(inclined, pair.smoothing)
    step = pair.grid_step / 4
    Yr = np.arange(rail.ymin, rail.ymax, step)
    Zr = rail(Yr)
    z_gauge = Zr.max() - pair.gauge_depth
    inner = Yr < Yr[np.argmax(Zr)]
    above = np.nonzero(inner & (Zr >= z_gauge))[0]
    if above.size == 0 or above[0] == 0:
        raise ContactGeometryError(
            f"rail profile {rail_profile.name} does not reach {pair.gauge_depth * 1e3:.0f} mm "
            f"below its top on the gauge side: cannot place the gauge point"
        )
    i = above[0]
    Y_gauge = np.interp(z_gauge, Zr[i - 1 : i + 1], Yr[i - 1 : i + 1])
    rail_offset = pair.gauge / 2 - Y_gauge
    wheel_y = np.arange(wheel.ymin, wheel.ymax, step)
    return PlacedSide(
        pair=pair, wheel=wheel, rail=rail, rail_angle=alpha, rail_offset=rail_offset,
        wheel_offset=pair.flange_back / 2 + pair.taping_line,
        wheel_y=wheel_y, wheel_z=wheel(wheel_y), wheel_dz=wheel(wheel_y, 1),
        rail_Y=Yr + rail_offset, rail_Z=Zr,
        # back to the upright rail's own lateral coordinate
        rail_y=Yr * np.cos(alpha) + Zr * np.sin(alpha),
    )


def place_pair(pair):
    """Fit the splines and place both rails in their side frames (gauge points at ``gauge/2``).

    Parameters
    ----------
    pair : WheelRailPair

    Returns
    -------
    tuple of PlacedSide
        Left and right side.
    """
    wheel = SmoothProfile(pair.wheel, pair.smoothing)
    left = _place_rail(pair, pair.rail, wheel)
    right = left if pair.rail_right is pair.rail else _place_rail(pair, pair.rail_right, wheel)
    return left, right


def wheel_silhouette(placed, shift, yaw, roll, height):
    """The wheel surface seen along the track (silhouette) in one side frame.

    Parameters
    ----------
    placed : PlacedSide
    shift, yaw, roll : float
        Wheelset lateral shift (m), yaw and roll (rad) as seen in this side frame.
    height : float
        Height of the axle centre above the nominal running-circle plane, m.

    Returns
    -------
    Y, Z, X : ndarray
        Lateral and vertical position of the silhouette (m) and the longitudinal
        position of the seen point relative to the axle centre (m).
    y_wheel : ndarray
        The wheel profile coordinate of each point, m.
    """
    return _silhouette_nb(placed.wheel_y, placed.wheel_z, placed.wheel_dz, placed.wheel_offset,
                          placed.pair.wheel_radius, shift, yaw, roll, height, True, -np.inf, np.inf)


@njit(cache=True)
def _silhouette_nb(yw, zw, dzw, wheel_offset, wheel_radius, shift, yaw, roll, height, fields, Y_lo, Y_hi):
    """:func:`wheel_silhouette` on the profile arrays: the points seen, increasing in Y.

    Only the points that span ``[Y_lo, Y_hi]`` are returned (with the first
    point at or below ``Y_lo`` and the first at or above ``Y_hi``, so that
    interpolation inside it is unchanged). ``fields`` False leaves X and
    y_wheel unset (the gap alone needs Y and Z).
    """
    n = yw.size
    Y, Z, X, y = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    tan_yaw, cy, sy = np.tan(yaw), np.cos(yaw), np.sin(yaw)
    cr, sr = np.cos(roll), np.sin(roll)
    m = 0
    seen = -np.inf
    for k in range(n):
        r = wheel_radius - zw[k]
        a = wheel_offset + yw[k]
        sin_t, cos_t = 0.0, 1.0
        if yaw != 0.0:
            sin_t = min(1.0, max(-1.0, dzw[k] * tan_yaw))
            cos_t = np.sqrt(1.0 - sin_t * sin_t)
        Y0 = a * cy + r * sin_t * sy
        Z0 = -r * cos_t
        Yk = Y0 * cr - Z0 * sr + shift
        if Yk <= seen:  # hidden behind the points already seen (the flange's back)
            continue
        seen = Yk
        if Yk <= Y_lo:
            m = 0  # overwrite: only the last point at or below Y_lo is kept
        Y[m], Z[m] = Yk, Y0 * sr + Z0 * cr + height + wheel_radius
        if fields:
            X[m], y[m] = -a * sy + r * sin_t * cy, yw[k]
        m += 1
        if Yk >= Y_hi:
            break
    return Y[:m], Z[:m], X[:m], y[:m]


@njit(cache=True)
def _interp_sorted_nb(x, xp, fp):
    """``np.interp`` for increasing ``x`` inside ``[xp[0], xp[-1]]``: one pass over both."""
    out = np.empty(x.size)
    j = 0
    for i in range(x.size):
        while j < xp.size - 2 and xp[j + 1] <= x[i]:
            j += 1
        out[i] = fp[j] + (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (x[i] - xp[j])
    return out


def _gap(placed, shift, yaw, roll, height, fields=True):
    """:func:`gap_function`'s grid Y and gap with the rail's height there; with ``fields``, its other fields.

    Returns ``Y, gap, rail_Z`` and, with ``fields``, ``y_wheel, y_rail, X``.
    """
    Yw, Zw, Xw, yw = _silhouette_nb(placed.wheel_y, placed.wheel_z, placed.wheel_dz, placed.wheel_offset,
                                    placed.pair.wheel_radius, shift, yaw, roll, height, fields,
                                    placed.rail_Y[0], placed.rail_Y[-1])  # the part over the rail
    lo = max(Yw[0], placed.rail_Y[0])
    hi = min(Yw[-1], placed.rail_Y[-1])
    if hi - lo < 10 * placed.pair.grid_step:
        raise ContactGeometryError(
            f"wheel {placed.pair.wheel.name} and rail {placed.rail.profile.name} do not overlap "
            f"laterally at shift {shift * 1e3:.2f} mm"
        )
    Y = np.arange(lo, hi, placed.pair.grid_step)
    rail_Z = _interp_sorted_nb(Y, placed.rail_Y, placed.rail_Z)
    gap = _interp_sorted_nb(Y, Yw, Zw) - rail_Z
    if not fields:
        return Y, gap, rail_Z
    return (Y, gap, rail_Z, _interp_sorted_nb(Y, Yw, yw), _interp_sorted_nb(Y, placed.rail_Y, placed.rail_y),
            _interp_sorted_nb(Y, Yw, Xw))


def gap_function(placed, shift, yaw, roll, height):
    """Vertical gap between wheel silhouette and rail on the common lateral grid.

    Returns
    -------
    Y : ndarray
        Lateral grid in the side frame, m.
    gap : ndarray
        Wheel height minus rail height, m (negative: overlap).
    y_wheel, y_rail, X : ndarray
        Wheel and rail profile coordinates and longitudinal lead at each grid point, m.
    """
    Y, gap, _, y_wheel, y_rail, X = _gap(placed, shift, yaw, roll, height)
    return Y, gap, y_wheel, y_rail, X


def _zones(Y, gap, separation):
    """Indices of the distinct local minima of ``gap`` (one per zone, lowest of each)."""
    interior = np.nonzero((gap[1:-1] <= gap[:-2]) & (gap[1:-1] < gap[2:]))[0] + 1
    zones = []
    for i in interior:
        if zones:
            j = zones[-1]
            if gap[j : i + 1].max() - max(gap[i], gap[j]) <= separation:
                if gap[i] < gap[j]:
                    zones[-1] = i
                continue
        zones.append(i)
    return zones


def contact_zones(placed, shift, yaw, roll, height, max_zones=2):
    """Contact zones of one wheel on its rail in the side frame.

    Parameters
    ----------
    placed : PlacedSide
    shift, yaw, roll : float
        Wheelset pose seen in this side frame (m, rad, rad).
    height : float
        Axle centre height above the nominal running-circle plane, m.
    max_zones : int
        Number of zones kept (the lowest gaps).

    Returns
    -------
    list of dict
        One dict per zone with the keys :data:`ZONE_FIELDS` (SI units), ordered
        from the field side (tread) to the gauge side (flange).
    """
    pair = placed.pair
    Y, gap, yw, yr, X = gap_function(placed, shift, yaw, roll, height)
    idx = _zones(Y, gap, pair.zone_separation)
    idx = [i for i in idx if gap[i] - gap[idx].min() <= pair.max_gap] if idx else []
    idx = sorted(sorted(idx, key=lambda i: gap[i])[:max_zones], reverse=True)
    h = pair.grid_step
    zones = []
    for i in idx:
        zones.append(_zone_dict(placed, Y, yw, yr, X, *_vertex(Y, gap, i, h)))
    return zones


def _vertex(Y, gap, i, h):
    """Position and gap of the parabola through the grid minimum ``i`` of the gap and its neighbours."""
    g0, g1, g2 = gap[i - 1], gap[i], gap[i + 1]
    den = g0 - 2 * g1 + g2
    t = 0.5 * (g0 - g2) / den if den > 0 else 0.0
    return Y[i] + t * h, g1 - 0.25 * (g0 - g2) * t


def _zone_dict(placed, Y, yw, yr, X, Yc, gmin):
    """The fields :data:`ZONE_FIELDS` of a contact point at ``Y = Yc`` with gap ``gmin``."""
    pair = placed.pair
    y_wheel = float(np.interp(Yc, Y, yw))
    y_rail = float(np.interp(Yc, Y, yr))
    Y_incl = Yc - placed.rail_offset  # in the inclined rail's frame
    z_rail, rail_slope, rail_curvature = placed.rail.local(Y_incl)
    z_wheel, wheel_slope, wheel_curvature = placed.wheel.local(y_wheel)
    angle = float(np.arctan(rail_slope))
    r = pair.wheel_radius - z_wheel
    wheel_angle = float(np.arctan(wheel_slope))
    # principal relative curvatures (Hertz A, B): rolling direction from the
    # wheel's circumferential curvature cos(gamma_w)/r (Meusnier), straight rail;
    # lateral from the profile curvatures, convex wheel and convex rail positive
    A = 0.5 * np.cos(wheel_angle) / r
    B = 0.5 * (wheel_curvature - rail_curvature)
    return dict(
        gap=float(gmin), y_contact=float(Yc),
        z_contact=z_rail,
        x_contact=float(np.interp(Yc, Y, X)), y_rail=y_rail, y_wheel=y_wheel,
        contact_angle=angle, rolling_radius=r, curvature_long=float(A),
        curvature_lat=float(B),
    )


#: angle between wheel and rail surface (rad) at which a point that is no minimum of the gap stops
#: standing in for a region's zone
EDGE_ANGLE = 0.1
#: gap added to such a point at and beyond :data:`EDGE_ANGLE`, m
EDGE_LIFT = 0.01


#: two minima of the gap in one region whose gaps differ by this share one zone with weight 1/e, m:
#: the approach of a loaded zone (about 0.1 mm), within which both carry load
BLEND_GAP = 1e-4


def _blend(zones):
    """One zone for the minima of the gap in one region: the lowest gap, the fields weighted by closeness to it.

    A minimum within about :data:`BLEND_GAP` of the lowest is loaded too (a
    loaded zone's approach is about 0.1 mm); its weight
    ``exp(-(gap - gap_min) / BLEND_GAP)`` makes the zone move continuously,
    not jump, where two minima exchange.
    """
    if len(zones) == 1:
        return zones[0]
    gaps = np.array([z["gap"] for z in zones])
    w = np.exp(-(gaps - gaps.min()) / BLEND_GAP)
    w /= w.sum()
    blended = {k: float(sum(wi * z[k] for wi, z in zip(w, zones))) for k in zones[0]}
    blended["gap"] = float(gaps.min())
    return blended


def region_zones(placed, shift, yaw, roll, height):
    """The contact zones of a wheel's tread and flange regions: the lowest gap in each.

    The wheel profile is split at ``pair.flange_root``; in each region the
    zone is its lowest distinct local minimum of the gap (minima merged as in
    :func:`contact_zones`), blended with the region's other minima within
    about :data:`BLEND_GAP` of it (:func:`_blend`: two minima that exchange
    move the zone continuously). A region without a minimum (its contact has
    moved into the other region) gives its point closest to contact
    once the gap is lifted by up to :data:`EDGE_LIFT` where wheel and rail
    are not tangent (smoothly in the angle between them), its contact angle
    turned towards the wheel's slope by the same measure. The gap of each
    zone is then continuous as a minimum moves across the flange root, and
    a zone keeps its region whatever the rail (a switch blade rising beside
    the stock rail) or the shift: the zones of a contact table
    (:mod:`railmodel.contact.tables`) correspond from one shift and one
    station to the next by construction, and the two-point contacts of a
    wheel (tread and flange root) have a zone each.

    Parameters
    ----------
    placed : PlacedSide
    shift, yaw, roll, height : float
        Wheelset pose seen in this side frame (as :func:`contact_zones`).

    Returns
    -------
    list of (dict or None)
        The tread zone and the flange zone (fields :data:`ZONE_FIELDS`), None
        where the region does not lie over the rail.
    """
    Y, gap, rail_Z, yw, yr, X = _gap(placed, shift, yaw, roll, height)
    h = placed.pair.grid_step
    mismatch = np.abs(np.arctan(np.gradient(gap + rail_Z, h)) - np.arctan(np.gradient(rail_Z, h)))
    tangency = np.minimum(1.0, (mismatch / EDGE_ANGLE) ** 2)
    zones = []
    for region in (yw >= placed.pair.flange_root, yw < placed.pair.flange_root):
        if not region.any():
            zones.append(None)
            continue
        idx = np.nonzero(region)[0]
        inner = idx[_zones(Y[idx], gap[idx], placed.pair.zone_separation)] if idx.size > 2 else idx[:0]
        if inner.size:
            zones.append(_blend([_zone_dict(placed, Y, yw, yr, X, *_vertex(Y, gap, i, h)) for i in inner]))
            continue
        # no minimum of its own (its contact has moved into the other region): the point
        # closest to contact once the gap is lifted where wheel and rail are not tangent, its
        # contact angle turned towards the wheel's slope by the same measure (the rail's slope at a
        # point it does not touch, a flange root over the gauge face, up to 90 deg, would make the
        # run-time gap hypersensitive to roll); both continuous as a minimum leaves the region
        lifted = gap[idx] + EDGE_LIFT * tangency[idx]
        i = idx[np.argmin(lifted)]
        zone = _zone_dict(placed, Y, yw, yr, X, Y[i], float(lifted.min()))
        wheel_angle = float(np.arctan(placed.wheel(zone["y_wheel"], 1)))
        zone["contact_angle"] += tangency[i] * (wheel_angle - zone["contact_angle"])
        zones.append(zone)
    return zones


#: width of a wheel strip along the wheel profile's surface, m: the lateral resolution of the
#: strip-wise (Kik-Piotrowski) normal contact; a flange patch (2-4 mm half-width) spans 8-16 strips
STRIP_WIDTH = 5e-4

#: fields of a wheel strip (:func:`wheel_strips`), in the order of the last axis of its array
STRIP_FIELDS = (
    "y_wheel",  # strip centre in the wheel profile's own lateral coordinate, m
    "arm",  # lateral distance of the strip centre from the wheelset centre at zero roll, m
    "radius",  # distance of the strip centre from the wheel axis (rolling radius), m
    "angle",  # slope angle of the wheel surface, rad, positive towards the flange
    "long_radius",  # radius of curvature in the rolling direction, r / cos(angle) (Meusnier), m
    "flange",  # 1 in the flange region (y_wheel < pair.flange_root), 0 in the tread region
)


def wheel_strips(placed, width=STRIP_WIDTH):
    """Fixed strips of the wheel profile, of equal width along its surface, from the flange tip to the field side.

    A strip is a part of the wheel: its position, rolling radius and slope
    do not depend on the wheelset's pose, only its gap to the rail does
    (:func:`strip_gaps`). The back of the flange (beyond its tip) never
    meets the rail head and has no strips.

    Parameters
    ----------
    placed : PlacedSide
    width : float
        Strip width along the profile's surface, m.

    Returns
    -------
    ndarray, shape (n, len(STRIP_FIELDS))
        The fields :data:`STRIP_FIELDS` of each strip.
    """
    y, z, dz = placed.wheel_y, placed.wheel_z, placed.wheel_dz
    tip = int(np.argmin(z))  # the flange tip: the largest radius
    y, z, dz = y[tip:], z[tip:], dz[tip:]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))])
    centres = (np.arange(int(arc[-1] / width)) + 0.5) * width
    yw = np.interp(centres, arc, y)
    pair = placed.pair
    radius = pair.wheel_radius - np.interp(yw, y, z)
    angle = np.arctan(np.interp(yw, y, dz))
    return np.stack([yw, placed.wheel_offset + yw, radius, angle, radius / np.cos(angle),
                     (yw < pair.flange_root).astype(float)], axis=-1)


def strip_gaps(placed, strips, shift, roll, height):
    """Vertical gap between each wheel strip and the rail, wheelset without yaw, in one side frame.

    Parameters
    ----------
    placed : PlacedSide
    strips : ndarray
        From :func:`wheel_strips`.
    shift, roll : float
        Lateral shift (m) and roll (rad) seen in this side frame.
    height : float
        Height of the axle centre above the nominal running-circle plane, m.

    Returns
    -------
    ndarray, shape (n,)
        Wheel height minus rail height under each strip centre, m (negative:
        overlap); ``nan`` where the strip is not over the rail.
    """
    a, r = strips[:, 1], strips[:, 2]
    cr, sr = np.cos(roll), np.sin(roll)
    Y = a * cr + r * sr + shift
    Z = a * sr - r * cr + height + placed.pair.wheel_radius
    gap = Z - np.interp(Y, placed.rail_Y, placed.rail_Z)
    gap[(Y < placed.rail_Y[0]) | (Y > placed.rail_Y[-1])] = np.nan
    return gap


def side_poses(shift, yaw, roll):
    """The pose as seen in the left and the right side frame."""
    return ((shift, yaw, roll), (-shift, -yaw, -roll))


def min_gap(placed, shift, yaw, roll, height):
    """Smallest gap of each wheel (left, right), m; ``placed`` from :func:`place_pair`."""
    return tuple(
        _gap(side, s, p, r, height, fields=False)[1].min()
        for side, (s, p, r) in zip(placed, side_poses(shift, yaw, roll))
    )


def rigid_contact(placed, shift, yaw=0.0, roll_bracket=0.05, roll_guess=None):
    """Roll and height of a rigid wheelset that touches both rails (both smallest gaps zero).

    Parameters
    ----------
    placed : tuple of PlacedSide
        From :func:`place_pair`.
    shift : float
        Lateral shift of the wheelset, m (positive left).
    yaw : float
        Yaw angle, rad (positive nose left).
    roll_bracket : float
        The roll is searched in ``[-roll_bracket, roll_bracket]``, rad.
    roll_guess : float, optional
        A roll close to the solution, rad (a neighbouring shift's): the
        search starts within :data:`ROLL_GUESS_WIDTH` of it. The root is the
        same (the gap mismatch is monotonic in the roll), found in fewer steps.

    Returns
    -------
    roll, height : float
        Roll (rad, positive lifts the left wheel) and axle height above the
        nominal running-circle plane (m).
    """

    def mismatch(roll):
        gl, gr = min_gap(placed, shift, yaw, roll, 0.0)
        return gl - gr

    brackets = [(-roll_bracket, roll_bracket)]
    if roll_guess is not None:
        brackets.insert(0, (roll_guess - ROLL_GUESS_WIDTH, roll_guess + ROLL_GUESS_WIDTH))
    for lo, hi in brackets:
        try:
            roll = brentq(mismatch, lo, hi, xtol=1e-12)
            break
        except ValueError:  # no sign change in this bracket
            continue
    else:
        raise ContactGeometryError(
            f"no roll within +-{roll_bracket} rad lets wheel {placed[0].pair.wheel.name} touch both "
            f"rails {placed[0].pair.rail.name} at shift {shift * 1e3:.2f} mm (wheel climbed or fell off?)"
        )
    height = -min_gap(placed, shift, yaw, roll, 0.0)[0]
    return roll, height


#: half width of the first roll bracket about a guess, rad
ROLL_GUESS_WIDTH = 5e-4


def wheelset_contact(placed, shift, yaw=0.0, max_zones=2):
    """Contact zones of both wheels of a rigid wheelset in rigid contact with the rails.

    Parameters
    ----------
    placed : tuple of PlacedSide
        From :func:`place_pair`.
    shift : float
        Lateral shift, m (positive left).
    yaw : float
        Yaw, rad (positive nose left).
    max_zones : int
        Zones kept per wheel.

    Returns
    -------
    dict
        ``roll`` (rad), ``height`` (m) and ``left``/``right``: lists of zone
        dicts (see :func:`contact_zones`; side-frame quantities, so the right
        wheel's numbers are those of its mirror image).
    """
    roll, height = rigid_contact(placed, shift, yaw)
    left, right = (
        contact_zones(side, s, p, r, height, max_zones)
        for side, (s, p, r) in zip(placed, side_poses(shift, yaw, roll))
    )
    return dict(roll=roll, height=height, left=left, right=right)


def flangeway_clearance(placed):
    """Horizontal distance between flange and gauge face of the centred wheelset, m.

    The nominal geometric reference for the onset of flange contact: the
    distance, at the gauge measuring height (``gauge_depth`` below the top of
    the rail), from the wheel's flange face to the rail's gauge point, with
    the centred wheelset touching the rail top (no roll).

    Parameters
    ----------
    placed : PlacedSide
        One side of :func:`place_pair`.

    Returns
    -------
    float
        Clearance, m. For nominal dimensions it is ``(gauge - flange_back) / 2
        - flange thickness`` measured at that height; S1002 (32.5 mm at 10 mm
        below the taping line) in 1435/1360 mm gives about 5 mm.
    """
    Y, gap, *_ = gap_function(placed, 0.0, 0.0, 0.0, 0.0)
    Yw, Zw, _, _ = wheel_silhouette(placed, 0.0, 0.0, 0.0, -gap.min())
    z_gauge = placed.rail_Z.max() - placed.pair.gauge_depth
    tip = np.argmin(Zw)
    face = slice(tip, tip + np.argmax(Zw[tip:] >= z_gauge) + 1)
    Y_flange = np.interp(z_gauge, Zw[face], Yw[face])
    return float(placed.pair.gauge / 2 - Y_flange)
