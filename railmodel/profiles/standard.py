"""Standard wheel and rail profiles generated from their analytic definitions.

Every generator returns a :class:`~railmodel.profiles.profile.Profile` in the
package's conventions (metres, ``y`` strictly increasing towards the field
side, ``z`` up; see :mod:`railmodel.profiles.profile`), sampled at (nearly)
uniform arc length.

References
----------
.. [1] EN 13715:2020, Railway applications - Wheelsets and bogies - Wheels -
   Tread profile (profile S1002, h28, e32.5, flange angle 70 deg).
.. [2] UIC 510-2, Trailing stock: wheels and wheelsets - Conditions concerning
   the use of wheels of various diameters (S1002 section definitions A-H).
.. [3] EN 13674-1:2011, Railway applications - Track - Rail - Part 1: Vignole
   railway rails 46 kg/m and above (profiles 54E1 and 60E1).
"""

import numpy as np

from railmodel.profiles.profile import Profile

#: Arc-length spacing of the generated points, m.
DEFAULT_SPACING = 0.2e-3

# S1002 in the UIC 510-2 / EN 13715 notation: lateral coordinate S (mm), positive
# towards the field side (outer face of the rim), origin at the taping line;
# F(S) (mm) the depth of the profile below the taping line (flange positive).
# Sections A (outer tread) ... H (flange back); bounds in mm, from the standard.
_S1002_BOUNDS = (-70.0, -62.764705882, -49.662510381, -39.764473993,
                 -38.426669071, -35.0, -26.0, 32.15796, 60.0)
_S1002_A = (1.364323640, 0.066666667)
_S1002_B = (0.0, 3.358537058e-02, 1.565681624e-03, 2.810427944e-05,
            5.844240864e-08, 1.562379023e-08, 5.309217349e-15,
            5.957839843e-12, 2.646656573e-13)
_S1002_C = (4.320221063e+03, 1.038384026e+03, 1.065501873e+02, 6.051367875,
            2.054332446e-01, 4.169739389e-03, 4.687195829e-05, 2.252755540e-07)
_S1002_D = (16.446, 13.0, 26.210665)           # F = A - sqrt(B^2 - (S + C)^2)
_S1002_E = (93.576667419, 2.747477419)          # F = -A - B S (70 deg flank)
_S1002_F = (8.834924130, 20.0, 58.558326413)    # F = A + sqrt(B^2 - (S + C)^2)
_S1002_G = (16.0, 12.0, 55.0)                   # flange tip, F_max = 28
_S1002_H = (9.519259302, 20.5, 49.5)            # flange back, vertical at S = -70


def _s1002_depth(s):
    """S1002 depth F (mm, down positive) at lateral coordinates ``s`` (mm), sections A-H."""
    s = np.asarray(s, dtype=float)
    b = _S1002_BOUNDS
    arc = lambda c, sign: c[0] + sign * np.sqrt(np.maximum(c[1] ** 2 - (s + c[2]) ** 2, 0.0))
    signs_b = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1], dtype=float)
    poly_b = sum(sg * c * s ** k for k, (c, sg) in enumerate(zip(_S1002_B, signs_b)))
    poly_c = -sum(c * s ** k for k, c in enumerate(_S1002_C))
    conds = [s < b[1], s < b[2], s < b[3], s < b[4], s < b[5], s < b[6], s < b[7]]
    values = [arc(_S1002_H, 1), arc(_S1002_G, 1), arc(_S1002_F, 1),
              -_S1002_E[0] - _S1002_E[1] * s, arc(_S1002_D, -1), poly_c, poly_b]
    return np.select(conds, values, default=_S1002_A[0] - _S1002_A[1] * s)


def _resample(y, z, spacing):
    """Resample the polyline ``(y, z)`` at uniform arc length ``spacing`` (same units)."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))])
    n = max(int(np.ceil(s[-1] / spacing)), 2) + 1
    t = np.linspace(0.0, s[-1], n)
    return np.interp(t, s, y), np.interp(t, s, z)


def _arc(center, radius, phi0, phi1, n=400):
    """Points of the circle ``center``, ``radius`` from angle ``phi0`` to ``phi1`` (rad)."""
    phi = np.linspace(phi0, phi1, n)
    return center[0] + radius * np.cos(phi), center[1] + radius * np.sin(phi)


def s1002(spacing=DEFAULT_SPACING):
    """Wheel profile S1002 (flange height 28 mm, flange thickness 32.5 mm, 70 deg).

    Evaluates the eight sections A-H of the S1002 definition (polynomials of
    degree 8 and 7 on the tread and flange root, a 70 deg straight flank, and
    circular arcs R13, R20, R12 and R20.5 on the flange) with the coefficients
    of UIC 510-2 [2]_ / EN 13715 [1]_, from the flange back (70 mm from the
    taping line, where section H is vertical) to 60 mm on the field side.

    Parameters
    ----------
    spacing : float, default 0.2e-3
        Arc-length distance between the returned points, m.

    Returns
    -------
    Profile
        ``kind="wheel"``, ``y`` from -0.070 to 0.060 m, origin at the taping
        line, ``z`` up (the flange tip at ``y = -0.055`` has ``z = -0.028``).

    Notes
    -----
    Only the nominal flange thickness e = 32.5 mm is generated; the thinner
    EN 13715 variants (e = 28 ... 31.5 mm) are not implemented. Section
    coefficients were checked against the Manchester benchmark S1002 file
    (``MBench_S1002_v3.prw``, see ``tests/test_profiles.py``). References:
    the module's [1]_ and [2]_.
    """
    b = _S1002_BOUNDS
    parts = []
    # section H as an arc parameterised by angle, exact at its vertical tangent S = -70
    a, r, c = _S1002_H
    phi_h = np.arctan2(-(b[1] + c), np.sqrt(r ** 2 - (b[1] + c) ** 2))
    s_h, f_h = _arc((-c, a), r, np.pi, np.pi / 2 + phi_h)
    parts.append((s_h, f_h))
    s_rest = np.linspace(b[1], b[-1], 40001)
    parts.append((s_rest, _s1002_depth(s_rest)))
    s = np.concatenate([p[0] for p in parts])
    f = np.concatenate([p[1] for p in parts])
    y, z = _resample(s * 1e-3, -f * 1e-3, spacing)
    return Profile(y, z, kind="wheel", name="S1002",
                   source="EN 13715 / UIC 510-2 sections A-H, railmodel.profiles.standard.s1002",
                   meta={"flange_thickness_m": 0.0325, "flange_height_m": 0.028,
                         "flange_angle_deg": 70.0, "taping_line_from_flange_back_m": 0.070})


def _rail_head(x_r300, x_r80, z_underside, radii=(0.300, 0.080, 0.013),
               flank=1 / 20, underside_slope=1 / 2.75, fillet=0.003, spacing=DEFAULT_SPACING):
    """Symmetric rail head of EN 13674-1 type: crown arcs, 1:20 flanks, fillet.

    The field-side half (``y >= 0``) is built and mirrored: arc ``radii[0]``
    centred below the origin up to ``y = x_r300``, tangent arc ``radii[1]`` up
    to ``y = x_r80``, tangent gauge-corner arc ``radii[2]`` until its tangent
    has the flank inclination, the straight ``flank`` (horizontal : vertical)
    and the ``fillet`` towards the head underside (line of slope
    ``underside_slope`` through ``(0, z_underside)``) up to the fillet's
    vertical tangent, the last point where ``y`` is monotonic. All lengths m.
    """
    r1, r2, r3 = radii
    c1 = np.array([0.0, -r1])
    p1 = np.array([x_r300, -r1 + np.sqrt(r1 ** 2 - x_r300 ** 2)])
    c2 = p1 + (c1 - p1) * (r2 / r1)
    p2 = np.array([x_r80, c2[1] + np.sqrt(r2 ** 2 - (x_r80 - c2[0]) ** 2)])
    c3 = p2 + (c2 - p2) * (r3 / r2)
    phi_flank = np.arctan(flank)              # outward normal of the flank (1, -1/flank)
    p3 = c3 + r3 * np.array([np.cos(phi_flank), np.sin(phi_flank)])
    # fillet centre: flank and underside offset inwards by the fillet radius
    n_flank = np.array([np.cos(phi_flank), np.sin(phi_flank)])
    d_under = np.array([1.0, underside_slope]) / np.hypot(1.0, underside_slope)
    n_under = np.array([-d_under[1], d_under[0]])   # upward (into the head) normal
    # solve n_flank.(c - p3) = -fillet and n_under.(c - (0, z_u)) = +fillet
    a = np.array([n_flank, n_under])
    rhs = np.array([n_flank @ p3 - fillet, n_under @ np.array([0.0, z_underside]) + fillet])
    cf = np.linalg.solve(a, rhs)
    t_flank = cf + fillet * n_flank                  # fillet/flank tangent point
    segs = [
        _arc(c1, r1, np.pi / 2, np.arctan2(p1[1] - c1[1], p1[0] - c1[0])),
        _arc(c2, r2, np.arctan2(p1[1] - c2[1], p1[0] - c2[0]),
             np.arctan2(p2[1] - c2[1], p2[0] - c2[0])),
        _arc(c3, r3, np.arctan2(p2[1] - c3[1], p2[0] - c3[0]), phi_flank),
        (np.linspace(p3[0], t_flank[0], 400), np.linspace(p3[1], t_flank[1], 400)),
        _arc(cf, fillet, phi_flank, 0.0, n=50),
    ]
    yh = np.concatenate([s[0] for s in segs])
    zh = np.concatenate([s[1] for s in segs])
    yh, zh = _resample(yh, zh, spacing)
    y = np.concatenate([-yh[:0:-1], yh])
    z = np.concatenate([zh[:0:-1], zh])
    meta = {"head_width_m": 2 * (cf[0] + fillet), "flank_bottom_depth_m": -cf[1],
            "gauge_corner_arc_end_m": p3.tolist()}
    return y, z, meta


def rail_60e1(spacing=DEFAULT_SPACING):
    """Rail head profile 60E1 (ex UIC 60) of EN 13674-1, upright.

    Crown R300 to y = +-10.228 mm (chord 20.456 mm), R80 to +-26.0265 mm
    (52.053 mm), gauge-corner R13 tangent to the 1:20 flanks, and the R3
    fillet towards the 1:2.75 head underside (through z = -51 mm on the axis),
    ending where the fillet is vertical (head width 72 mm).

    Parameters
    ----------
    spacing : float, default 0.2e-3
        Arc-length distance between the returned points, m.

    Returns
    -------
    Profile
        ``kind="rail"``, origin on the top of the head on the axis of
        symmetry, upright (not inclined: see
        :func:`railmodel.profiles.placement.incline`).

    Notes
    -----
    The profile 60E1 drawing of EN 13674-1 [3]_.
    """
    y, z, meta = _rail_head(10.228e-3, 26.0265e-3, -51e-3, spacing=spacing)
    return Profile(y, z, kind="rail", name="60E1",
                   source="EN 13674-1 60E1 head (R300/R80/R13, 1:20), "
                          "railmodel.profiles.standard.rail_60e1", meta=meta)


def rail_54e1(spacing=DEFAULT_SPACING):
    """Rail head profile 54E1 (ex UIC 54) of EN 13674-1, upright.

    Crown R300 to y = +-10.012 mm (chord 20.024 mm), R80 to +-24.8635 mm
    (49.727 mm), gauge-corner R13 tangent to the 1:20 flanks, and the R3
    fillet towards the 1:2.75 head underside (through z = -49.4 mm on the
    axis), ending where the fillet is vertical (head width 70 mm).

    Parameters
    ----------
    spacing : float, default 0.2e-3
        Arc-length distance between the returned points, m.

    Returns
    -------
    Profile
        ``kind="rail"``, origin on the top of the head on the axis of
        symmetry, upright.

    Notes
    -----
    The profile 54E1 drawing of EN 13674-1 [3]_.
    """
    y, z, meta = _rail_head(10.012e-3, 24.8635e-3, -49.4e-3, spacing=spacing)
    return Profile(y, z, kind="rail", name="54E1",
                   source="EN 13674-1 54E1 head (R300/R80/R13, 1:20), "
                          "railmodel.profiles.standard.rail_54e1", meta=meta)


#: The generators by profile name.
GENERATORS = {"S1002": s1002, "60E1": rail_60e1, "54E1": rail_54e1}
