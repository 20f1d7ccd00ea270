"""From a loaded scenario to the inputs of the quasi-static kernels.

The only place that knows both the YAML data model (:mod:`railmodel.config`)
and the argument lists of :mod:`railmodel.quasistatic`; the kernels know
nothing of files.
"""

from dataclasses import dataclass

import numpy as np

from railmodel.coupler_angle import QuasiStaticVehicle, pivot_positions
from railmodel.quasistatic import assess_train, yq_map

#: step between the evaluated train positions, m (the study's figures hold at 0.05 m)
POSITION_STEP = 0.05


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

    return QuasiStaticVehicle(
        mass=vehicle.mass,
        A=g.bogie_pivot_half_distance,
        B_front=overhang(coupler_front, "front"),
        B_rear=overhang(coupler_rear, "rear"),
        cg_height=g.load_transfer_height,
        contact_distance=vehicle.wheelset.contact_point_distance,
    )


def quasistatic_inputs(setup):
    """Quasi-static inputs of a :class:`railmodel.config.ScenarioSetup`.

    Efforts: a braking vehicle contributes ``-braking_coefficient``, a
    traction vehicle ``+traction_coefficient``; both are expressed relative
    to the scenario's coefficient (the larger of the two), so that a map over
    the coefficient scales every vehicle's effort together.
    Train positions run from the whole train on the track (last rear bogie
    pivot at s = 0) to the leading bogie pivot at the end of the alignment.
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
    s_front = np.arange(train_length, setup.track.alignment.length + 1e-9, POSITION_STEP)
    return QuasiStaticInputs(
        vehicles, lengths, effort, coefficient, s_front,
        np.radians(sc.assessment.flange_angle_deg), sc.assessment.nadal_friction,
    )


def assess_scenario(setup, method="study", s_front=None):
    """Quasi-static assessment (:func:`railmodel.quasistatic.assess_train`) of a scenario.

    ``s_front`` (m) restricts the train positions, e.g. to those a dynamic run
    covers; by default the whole passage over the track. The effort acts at
    every position.
    """
    q = quasistatic_inputs(setup)
    alignment = setup.track.alignment
    return assess_train(
        q.vehicles, q.coupler_lengths, q.effort, alignment.curvature,
        q.s_front if s_front is None else np.asarray(s_front, dtype=float),
        setup.scenario.speed, q.coefficient, cant=alignment.cant, method=method,
        flange_angle=q.flange_angle, friction=q.nadal_friction,
    )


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
