"""``railmodel contact``: contact points and forces of one wheelset on a rail pair (no multibody model)."""

import argparse
import json
import math

from railmodel.errors import RailmodelError

CONVENTIONS = """\
Axes and signs: track axes right-handed, x in the direction of travel, y to
the left, z up. --y is the lateral shift of the wheelset (m, positive left:
the left wheel's flange approaches the left rail's gauge face). --yaw is the
rotation about z (rad, positive turns the nose to the left); the roll (about
x, positive lifts the left wheel) follows from the rigid-wheelset
constraint. Fx_N, Fy_N, Fz_N: force of the wheel on the rail in track axes
(Fz negative: the wheel presses down). Patch Fx_N, Fy_N: creep forces of the
wheel on the rail in the contact-patch axes (x along the track, y lateral in
the contact plane); creepages: slip of the wheel relative to the rail over
the speed (longitudinal and lateral -, spin 1/m); y_rail_mm and y_wheel_mm in
each profile's own lateral coordinate (positive towards the field side);
contact_angle_deg positive towards the flange.
"""


def _positive(name, value, lo=0.0, hi=math.inf):
    if not (lo < value < hi) or not math.isfinite(value):
        raise RailmodelError(f"--{name} = {value!r}: expected a number in ({lo:g}, {hi:g})")


def register(subparsers):
    p = subparsers.add_parser(
        "contact",
        help="contact points, Hertz patches and creep forces of one wheelset",
        description=(
            "Contact geometry (tread and flange, two-point contact), Hertz normal contact "
            "and FASTSIM creep forces of one rigid wheelset on a rail pair, without the "
            "multibody model. The roll follows from the rigid-wheelset constraint, each "
            "wheel's approach from its vertical load."
        ),
        epilog=CONVENTIONS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--wheel", default="S1002", help="wheel profile name or file (default S1002)")
    p.add_argument("--rail", default="60E1", help="rail profile name or file (default 60E1)")
    p.add_argument("--inclination", type=float, default=0.025,
                   help="rail inclination as a slope, as in the track files (default 0.025 = 1:40; 0 = upright)")
    p.add_argument("--gauge", type=float, default=1.435, help="track gauge 14 mm below top of rail, m")
    p.add_argument("--flange-back", type=float, default=1.360, help="flange-back distance, m")
    p.add_argument("--wheel-radius", type=float, default=0.46, help="nominal rolling radius r0, m")
    p.add_argument("--y", type=float, default=0.0, help="lateral shift of the wheelset, m, positive left")
    p.add_argument("--yaw", type=float, default=0.0, help="yaw angle, rad, positive nose left")
    p.add_argument("--speed", type=float, default=1.0, help="forward speed V, m/s")
    p.add_argument("--spin", type=float, default=None,
                   help="wheel angular speed about the axle, rad/s (default V / r0)")
    p.add_argument("--lateral-speed", type=float, default=0.0, help="lateral velocity, m/s")
    p.add_argument("--load", type=float, default=1e4, help="vertical force on each wheel, N")
    p.add_argument("--friction", type=float, default=0.3, help="coefficient of friction")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args):
    from railmodel.contact.geometry import WheelRailPair
    from railmodel.contact.wheelset import ContactMaterial, evaluate_wheelset
    from railmodel.profiles import load_profile

    if not 0.0 <= args.inclination < 0.2:  # also refuses NaN
        raise RailmodelError(f"--inclination = {args.inclination!r}: expected a slope in [0, 0.2) "
                             "(0.025 for 1:40, 0 for upright rails)")
    _positive("gauge", args.gauge, 1.0, 2.0)
    _positive("flange-back", args.flange_back, 0.9, args.gauge)
    _positive("wheel-radius", args.wheel_radius, 0.2, 0.8)
    _positive("speed", args.speed)
    _positive("load", args.load)
    _positive("friction", args.friction, 0.0, 2.0)
    # "not <=" also refuses NaN
    if not abs(args.y) <= 0.03:
        raise RailmodelError(f"--y = {args.y!r} m: expected a lateral shift in metres within +-0.03")
    if not abs(args.yaw) <= 0.1:
        raise RailmodelError(f"--yaw = {args.yaw!r} rad: expected a yaw angle in radians within +-0.1")
    if not math.isfinite(args.lateral_speed):
        raise RailmodelError(f"--lateral-speed = {args.lateral_speed!r} m/s: expected a finite number")
    if args.spin is not None and not math.isfinite(args.spin):
        raise RailmodelError(f"--spin = {args.spin!r} rad/s: expected a finite number")
    pair = WheelRailPair(
        load_profile(args.wheel, kind="wheel"), load_profile(args.rail, kind="rail"),
        inclination=args.inclination, gauge=args.gauge, flange_back=args.flange_back,
        wheel_radius=args.wheel_radius,
    )
    res = evaluate_wheelset(pair, ContactMaterial(friction=args.friction), args.y, args.yaw,
                            args.speed, args.load, args.spin, args.lateral_speed)
    out = {"roll_rad": res["roll"]}
    for key in ("left", "right"):
        w = res[key]
        f = -w["force"]  # of the wheel on the rail
        out[key] = {
            "Fx_N": f[0], "Fy_N": f[1], "Fz_N": f[2],
            "patches": [
                {
                    "y_rail_mm": p["y_rail"] * 1e3, "y_wheel_mm": p["y_wheel"] * 1e3,
                    "contact_angle_deg": math.degrees(p["contact_angle"]),
                    "normal_force_N": p["normal_force"],
                    "Fx_N": -p["creep_force_long"], "Fy_N": -p["creep_force_lat"],
                    "a_mm": p["semi_axis_long"] * 1e3, "b_mm": p["semi_axis_lat"] * 1e3,
                    "pmax_MPa": p["max_pressure"] * 1e-6,
                    "creepages": {"longitudinal": p["creepage_long"], "lateral": p["creepage_lat"],
                                  "spin": p["spin"]},
                }
                for p in w["patches"]
            ],
        }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"roll {out['roll_rad'] * 1e3:.4f} mrad")
    for key in ("left", "right"):
        w = out[key]
        print(f"{key:5s} wheel on rail: Fx {w['Fx_N']:9.1f}  Fy {w['Fy_N']:9.1f}  Fz {w['Fz_N']:9.1f} N")
        for p in w["patches"]:
            print(f"      y_rail {p['y_rail_mm']:7.2f} y_wheel {p['y_wheel_mm']:7.2f} mm  "
                  f"angle {p['contact_angle_deg']:5.1f} deg  N {p['normal_force_N']:8.0f} N  "
                  f"a x b {p['a_mm']:.2f} x {p['b_mm']:.2f} mm  p0 {p['pmax_MPa']:5.0f} MPa  "
                  f"creep {p['creepages']['longitudinal']:+.2e} {p['creepages']['lateral']:+.2e} "
                  f"{p['creepages']['spin']:+.3f}/m")
    return 0
