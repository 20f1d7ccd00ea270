"""From a loaded scenario to the inputs of the kernels: quasi-static and contact.

The only place that knows both the YAML data model (:mod:`railmodel.config`)
and the argument lists of :mod:`railmodel.quasistatic` and of the contact
library (:func:`contact_setup`: the contact tables and law of a scenario's
train and track); the kernels know nothing of files.
"""

import math
from dataclasses import dataclass

import numpy as np

from railmodel.coupler_angle import QuasiStaticVehicle, pivot_positions
from railmodel.errors import SimulationError
from railmodel.quasistatic import assess_train, train_geometry, yq_map

#: step between the evaluated train positions, m (the study's figures hold at 0.05 m)
POSITION_STEP = 0.05
#: m, plain-rail station of the turnout contact table before the blade tip
SWITCH_PLAIN_MARGIN = 1.0


@dataclass(frozen=True)
class QuasiStaticInputs:
    vehicles: tuple  # QuasiStaticVehicle per vehicle, front to rear
    coupler_lengths: tuple  # D per coupler, m
    effort: np.ndarray  # signed effort per vehicle, relative to ``coefficient``
    coefficient: float  # braking (or traction) coefficient of the scenario
    s_front: np.ndarray  # train positions, m
    flange_angle: float  # rad
    nadal_friction: float


def _vehicle(vehicle, coupler_front, coupler_rear):
    """Quasi-static data of one vehicle; the overhang B depends on the coupler kind
    at that end (coupler pivot for Scharfenberg, headstock for buffers and chain)."""
    g = vehicle.geometry

    def overhang(coupler, end):  # a free end (no coupler) keeps the coupler pivot overhang
        return g.coupler_attachment("scharfenberg" if coupler is None else coupler.kind, end)

    bodies = ((vehicle.carbody, 1), (vehicle.bogie_frame, 2), (vehicle.wheelset, 4))
    return QuasiStaticVehicle(
        mass=vehicle.mass,
        A=g.bogie_pivot_half_distance,
        B_front=overhang(coupler_front, "front"),
        B_rear=overhang(coupler_rear, "rear"),
        cg_height=g.load_transfer_height,
        contact_distance=vehicle.wheelset.contact_point_distance,
        mass_centre_height=sum(b.mass * n * b.cg_height for b, n in bodies) / vehicle.mass,
        coupler_height_front=0.0 if coupler_front is None else coupler_front.height,
        coupler_height_rear=0.0 if coupler_rear is None else coupler_rear.height,
    )


def quasistatic_inputs(setup):
    """Quasi-static inputs of a :class:`railmodel.config.ScenarioSetup`.

    Efforts: a braking vehicle contributes ``-braking_coefficient``, a
    traction vehicle ``+traction_coefficient``; both are expressed relative
    to the scenario's coefficient (the larger of the two), so that a map over
    the coefficient scales every vehicle's effort together.
    Train positions run from the whole train on the track (last rear bogie
    pivot at s = 0) to the leading bogie pivot at the end of the alignment; a
    train longer than the track runs with its front over the whole track,
    its rear on the straight the alignment continues with before s = 0 (as
    a dynamic run places it).
    """
    train, sc = setup.train, setup.scenario
    couplers = (None,) + tuple(train.couplers) + (None,)
    vehicles = tuple(
        _vehicle(v, couplers[i], couplers[i + 1]) for i, v in enumerate(train.vehicles)
    )
    lengths = tuple(c.pivot_distance for c in train.couplers)
    sign = {"braking": -1.0, "traction": 1.0, "none": 0.0}
    own = {"braking": sc.braking_coefficient, "traction": sc.traction_coefficient, "none": 0.0}
    coefficient = max(own[e] for e in train.efforts)
    effort = np.array([sign[e] * (own[e] / coefficient if coefficient > 0 else 1.0) for e in train.efforts])
    if lengths:
        _, rear = pivot_positions(vehicles, lengths, np.array([0.0]))
        train_length = -float(rear.min())  # front pivot of vehicle 0 to the last rear pivot
    else:  # a lone vehicle
        train_length = 2.0 * vehicles[0].A
    length = setup.track.alignment.length
    s_front = np.arange(train_length if train_length < length else 0.0, length + 1e-9, POSITION_STEP)
    return QuasiStaticInputs(
        vehicles, lengths, effort, coefficient, s_front,
        np.radians(sc.assessment.flange_angle_deg), sc.assessment.nadal_friction,
    )


def assess_scenario(setup, method="study", s_front=None, geometry=None):
    """Quasi-static assessment (:func:`railmodel.quasistatic.assess_train`) of a scenario.

    ``s_front`` (m) restricts the train positions, e.g. to those a dynamic run
    covers; by default the whole passage over the track. The effort acts at
    every position. ``geometry``: :func:`scenario_geometry` of the same
    train, track, positions and method, if already computed.
    """
    q = quasistatic_inputs(setup)
    alignment = setup.track.alignment
    return assess_train(
        q.vehicles, q.coupler_lengths, q.effort, alignment.curvature,
        q.s_front if s_front is None else np.asarray(s_front, dtype=float),
        setup.scenario.speed, q.coefficient, cant=alignment.cant, method=method,
        flange_angle=q.flange_angle, friction=q.nadal_friction, geometry=geometry,
    )


def scenario_geometry(setup, method="study"):
    """:func:`railmodel.quasistatic.train_geometry` of a scenario's train over its whole passage."""
    q = quasistatic_inputs(setup)
    alignment = setup.track.alignment
    return train_geometry(q.vehicles, q.coupler_lengths, alignment.curvature, q.s_front, alignment.cant, method)


def effort_overrides(efforts, coefficient):
    """Scenario overrides that set the train's effort coefficient: braking, or traction for a pushing train.

    ``efforts``: the effort kinds of the train's vehicles (e.g. ``TrainSetup.efforts``). The coefficient
    of an effort the train has no vehicle for is set to 0 (a scenario file's braking coefficient does not
    stay on a variant of its train whose locomotive pushes).
    """
    kinds = {e for e in efforts if e != "none"}
    if kinds == {"traction"}:
        return {"traction_coefficient": coefficient, "braking_coefficient": 0.0}
    if "traction" not in kinds:
        return {"braking_coefficient": coefficient, "traction_coefficient": 0.0}
    return {"braking_coefficient": coefficient}


def at_grid_point(setup, speed, coefficient):
    """The loaded scenario at another speed (m/s) and effort coefficient (a point of a map's grid)."""
    import dataclasses

    update = {"speed": float(speed), **effort_overrides(setup.train.efforts, float(coefficient))}
    return dataclasses.replace(setup, scenario=setup.scenario.model_copy(update=update))


def unloading_map(setup, points=20, method="study"):
    """The quasi-static wheel unloading (:func:`assess_scenario`'s ``unloading``) over the scenario's grid.

    One assessment per point, ``points`` per axis of ``quasistatic_map``'s
    speed and braking ranges, on the train's geometry computed once (about
    8 ms a point for the 8-vehicle train).

    Returns
    -------
    railmodel.quasistatic.YQMap
        With the unloading Delta Q / Q0 in ``Y_Q``, ``wheels`` the ``(vehicle,
        bogie)`` of the governing wheel of each point (``wheel`` indexes them).
    """
    from railmodel.quasistatic import YQMap

    grid = setup.scenario.quasistatic_map
    speeds, coefficients = np.linspace(*grid.speeds, points), np.linspace(*grid.braking, points)
    values = np.empty((points, points))
    wheel = np.zeros((points, points), int)
    wheels = []
    geometry = scenario_geometry(setup, method)
    for i, V in enumerate(speeds):
        for j, mu in enumerate(coefficients):
            result = assess_scenario(at_grid_point(setup, V, mu), method, geometry=geometry)
            values[i, j] = result.unloading
            at = (result.unloading_wheel["vehicle"], result.unloading_wheel["bogie"])
            if at not in wheels:
                wheels.append(at)
            wheel[i, j] = wheels.index(at)
    return YQMap(speeds, coefficients, values, wheel, tuple(wheels))


def map_scenario(setup, method="study", points=None):
    """Quasi-static Y/Q map (:func:`railmodel.quasistatic.yq_map`) over the scenario's grid.

    ``points``: per axis, default the scenario's ``quasistatic_map.points``.
    """
    q = quasistatic_inputs(setup)
    grid = setup.scenario.quasistatic_map
    n = points or grid.points
    alignment = setup.track.alignment
    return yq_map(
        q.vehicles, q.coupler_lengths, q.effort, alignment.curvature, q.s_front,
        np.linspace(*grid.speeds, n), np.linspace(*grid.braking, n),
        cant=alignment.cant, method=method,
    )


# --- contact ----------------------------------------------------------------------------------------


def flange_height(profile):
    """Flange height of a wheel profile: depth of the flange tip below the taping line, m.

    The profile convention (railmodel.profiles.profile): ``z(0) = 0`` at the
    taping line, the flange at ``z < 0``, so the height is ``-min(z)``
    (28 mm for S1002, EN 13715).
    """
    return float(-np.min(profile.z))


def first_flange_contact(table, station=0):
    """Lateral shift of first flange contact of the left wheel in a contact table, m.

    The smallest shift ``y >= 0`` at which the left wheel's flange slot is the
    touching zone (table gap 0); for S1002 on 60E1 at 1435 mm and 1360 mm
    about 6 mm. The derailment monitor's lateral limit starts here. Not the
    geometric flangeway clearance of
    :func:`railmodel.contact.geometry.flangeway_clearance` (the gap at gauge
    height, 6.59 mm for the same pair).
    """
    from railmodel.contact.tables import FIELD

    gap = table.zones[station, :, 0, 1, FIELD["gap"]]
    touching = (table.shift >= 0) & (gap <= 1e-9)
    if not touching.any():
        raise SimulationError(f"contact table ({table.description}): no flange contact within "
                              f"{table.shift[-1] * 1e3:.1f} mm of lateral shift")
    return float(table.shift[np.argmax(touching)])



@dataclass(frozen=True)
class ContactSetup:
    """The contact law's data for a scenario: table, material, parameters, wheel profile."""

    table: object
    material: object
    params: tuple
    wheel_profile: object
    wheel_radius: float
    half_distance: float  # half the lateral distance of the taping lines, m


def contact_setup(setup, shift_max=None, plain_rails=False):
    """Contact table and law parameters for every wheelset of a scenario's train.

    One table for the whole train: every vehicle modelled in full must have
    the same wheelset geometry (profile, radius, flange back). The wheel profile is a shipped
    name (S1002) or a path as :func:`railmodel.profiles.load_profile` reads
    it; the rail profile a shipped name or a path relative to the track file.
    Friction: the scenario's ``wheel_rail_friction``; normal damping:
    ``simulation.contact_damping``. Plain track: one station with
    the track's rail profile on both sides. Turnout
    (:func:`railmodel.contact.tables.turnout_contact_table`): the switch
    profiles of the track file at their stations (``s`` from the switch
    start, the diverging route's outer rail), the stock rail profile on the
    inner rail, plain rail :data:`SWITCH_PLAIN_MARGIN` before the switch
    start; after the last switch station its profile holds on (the closure
    rails of the diverging curve worn like the switch end, as in the
    study's heavily worn turnout).

    Parameters
    ----------
    setup : railmodel.config.ScenarioSetup
    shift_max : float, optional
        Lateral range of the table, m (flangeway clearance + derailment
        margin must lie inside it). Default: the scenario's derailment
        margin + 15 mm (the flangeway clearance, about 6 mm, with room for
        the climb).
    plain_rails : bool
        The track's rail profile on both sides also for a turnout (the
        steady curving in its curve, :mod:`railmodel.curving`).

    Returns
    -------
    ContactSetup
    """
    from railmodel.config.loader import detailed_range, resolve
    from railmodel.contact.geometry import WheelRailPair
    from railmodel.contact.tables import build_contact_table, turnout_contact_table
    from railmodel.contact.wheelset import ContactMaterial, law_params
    from railmodel.profiles import load_profile, load_switch

    first, end = detailed_range(setup.scenario.simulation, len(setup.train.vehicles))
    detailed = setup.train.vehicles[first:end]  # only they have wheels on the rails (docs/method.md section 11)
    wheelsets = {(v.wheelset.wheel_profile, v.wheelset.nominal_wheel_radius, v.wheelset.flange_back_distance)
                 for v in detailed}
    if len(wheelsets) != 1:
        raise SimulationError(f"{setup.train.file}: the contact model takes one wheelset geometry for the "
                              f"vehicles in full, they have {len(wheelsets)}: {sorted(wheelsets)}")
    ws = detailed[0].wheelset
    track = setup.track.config
    if shift_max is None:
        shift_max = round(setup.scenario.simulation.derailment.lateral_margin + 0.015, 4)
    wheel = load_profile(ws.wheel_profile, kind="wheel")
    rail = load_profile(_track_file_path(setup, track.rail_profile), kind="rail")
    common = dict(inclination=track.rail_inclination, gauge=track.gauge, flange_back=ws.flange_back_distance,
                  wheel_radius=ws.nominal_wheel_radius)
    sim = setup.scenario.simulation
    strips_from = -math.inf
    if sim.approach_normal_contact is not None and not plain_rails:
        # the Hertz ellipses up to the plain-rail station before the blade tip (loader: a turnout track)
        strips_from = setup.track.turnout.s_switch_start - SWITCH_PLAIN_MARGIN
    material = ContactMaterial(friction=setup.scenario.wheel_rail_friction, damping=sim.contact_damping,
                               normal_contact=sim.normal_contact, strips_from=strips_from)
    if setup.track.turnout is None or plain_rails:
        table = build_contact_table([WheelRailPair(wheel, rail, **common)], [0.0], shift_max=shift_max,
                                    E_star=material.contact_modulus)
    else:
        turnout = setup.track.turnout
        switch = load_switch(resolve(setup.track.file, track.turnout.switch_profiles))
        table = turnout_contact_table(wheel, switch, switch_start=turnout.s_switch_start,
                                      outer_side="left" if turnout.direction == "right" else "right",
                                      plain_rail=rail, plain_margin=SWITCH_PLAIN_MARGIN,
                                      plain_after_switch=False, shift_max=shift_max,
                                      E_star=material.contact_modulus, **common)
    return ContactSetup(table, material, law_params(table, material), wheel, ws.nominal_wheel_radius,
                        ws.contact_point_distance / 2)


def _track_file_path(setup, name):
    """A profile named in the track file: a shipped name, or a path relative to that file."""
    from railmodel.config.loader import resolve

    path = resolve(setup.track.file, name)
    return str(path) if path.is_file() else name

