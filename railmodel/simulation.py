"""Dynamic run of a train scenario: solver, effort start, outputs, derailment, summary.

The runner builds the train (:func:`railmodel.model.train.build_train`) with
its wheel-rail forces in one contact object
(:class:`railmodel.model.contact_object.WheelRailContact` calling the contact
library's law :func:`railmodel.contact.wheelset.contact_law`), integrates it
with Exudyn's implicit generalized-alpha solver at the scenario's step (its
Newton Jacobian from :class:`railmodel.model.newton_jacobian.ContactNewtonJacobian`:
the suspension's part reused, the contact blocks fresh at every update), and
samples the outputs at the scenario's output rate on converged steps only (a
post-step function, so the contact kernel is evaluated once more per output
sample and never stores anything during Newton iterations).

A derailment or a divergence ends the run as a result, not as an error:

- *flange climb*: a wheel has risen above its static height by more than the
  flange height of its profile (the flange tip is on the rail head);
- *lateral displacement*: a wheelset is farther from the track centre than
  the flangeway clearance (from the contact table: the shift of first flange
  contact) plus ``derailment.lateral_margin``;
- *wheel lift-off*: a wheel has carried no contact force for longer than
  ``derailment.lift_off_time``;
- *solver failure*: Newton does not converge, or a wheelset leaves the track.

With ``simulation.track_model: co_running`` every wheelset runs on a
co-running track section (:mod:`railmodel.model.track_section`, the track
file's ``support``) that gives way laterally, vertically and in roll.

Outputs are an :class:`xarray.Dataset` with dimensions ``time`` x ``wheel``
(64), ``patch`` (2: tread, flange slot), ``wheelset`` (32), ``bogie`` (16),
``vehicle`` (8) and ``coupler`` (7), written to NetCDF by
:func:`write_results` (scipy engine), and a JSON summary (:func:`summarise`)
whose figures follow :mod:`railmodel.evaluation` (the 50 ms rule, the three
evaluation bases, EN 14363's 2 m mean); with track sections also their
displacements ``track_lateral``, ``track_vertical``, ``track_roll``.
"""

import json
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from railmodel.config.schema import KMH
from railmodel.errors import RailmodelError
from railmodel.model import exudyn_silent
from railmodel.model.contact_object import KINEMATICS
from railmodel.model.contact_object import PATCH_FIELDS as PATCH_OUTPUTS  # per-patch quantities of the Dataset
from railmodel.model.newton_jacobian import ContactNewtonJacobian

#: patch slots of a wheel in the outputs: the contact tables' regions of the wheel profile
PATCHES = ("tread", "flange")
#: wheel quantities of the Dataset (time x wheel), from the per-patch outputs summed over patches
WHEEL_SUMS = ("Y", "Q", "normal_force")
#: generalized-alpha spectral radius at infinity: damps the high-frequency contact modes
SPECTRAL_RADIUS = 0.8
#: m, plain-rail station of the turnout contact table before the blade tip
SWITCH_PLAIN_MARGIN = 1.0
#: Newton relative tolerance: the residual of a step is reduced by this factor (Exudyn: relativeTolerance)
NEWTON_RELATIVE_TOLERANCE = 0.1


class SimulationError(RailmodelError):
    """A run cannot be set up (bad combination of scenario, train and track)."""


# --- derailment detection ----------------------------------------------------------------------


@dataclass(frozen=True)
class Derailment:
    """How a run ended early: time (s), wheel index (or None), cause, and the value that tripped."""

    time: float
    wheel: Optional[int]
    cause: str
    value: float = float("nan")


class DerailmentMonitor:
    """Checks sampled wheel states against the derailment criteria (module docstring).

    Parameters
    ----------
    lateral_limit : float
        Wheelset lateral displacement from the track centre beyond which it
        derails, m (flangeway clearance + margin).
    flange_height : float
        Wheel rise above its static height at which the flange tip reaches
        the rail top, m.
    lift_off_time : float
        Longest time a wheel may carry no contact force, s.
    """

    def __init__(self, lateral_limit, flange_height, lift_off_time):
        self.lateral_limit = float(lateral_limit)
        self.flange_height = float(flange_height)
        self.lift_off_time = float(lift_off_time)
        self._airborne_since = None

    def check(self, t, lateral, rise, normal_force):
        """Check one sample.

        Parameters
        ----------
        t : float
            Time, s.
        lateral : (n_wheelsets,) lateral displacement of each wheelset centre, m.
        rise : (n_wheelsets, 2) rise of each wheel above its static height, m.
        normal_force : (n_wheelsets, 2) total normal force of each wheel, N.

        Returns
        -------
        Derailment or None
            Wheel index ``2 * wheelset + side`` (side 0 left, 1 right).
        """
        rise = np.asarray(rise, dtype=float)
        climb = rise > self.flange_height
        if climb.any():
            w = int(np.argmax(np.where(climb, rise, -np.inf)))
            return Derailment(t, w, "flange climb", float(rise.flat[w]))
        lateral = np.abs(np.asarray(lateral, dtype=float))
        off = lateral > self.lateral_limit
        if off.any():
            k = int(np.argmax(np.where(off, lateral, -np.inf)))
            side = 0 if rise[k, 0] >= rise[k, 1] else 1
            return Derailment(t, 2 * k + side, "lateral displacement", float(lateral[k]))
        unloaded = np.asarray(normal_force, dtype=float).ravel() <= 0.0
        if self._airborne_since is None:
            self._airborne_since = np.full(unloaded.shape, np.inf)
        if not unloaded.any():
            self._airborne_since.fill(np.inf)
            return None
        self._airborne_since = np.where(unloaded, np.minimum(self._airborne_since, t), np.inf)
        airborne = t - self._airborne_since
        if (airborne > self.lift_off_time).any():
            w = int(np.argmax(airborne))
            return Derailment(t, w, "wheel lift-off", float(airborne[w]))
        return None


def wheel_rise(vertical, roll, wheel_radius, half_distance):
    """Rise of each wheel above its static height, m.

    ``vertical - r0 + side * half_distance * sin(roll)`` with side +1 left,
    -1 right: the height of the wheel's taping-line circle above that of the
    centred wheelset (the wheelset centre stands ``r0`` above the rail tops).

    Parameters
    ----------
    vertical, roll : (n,) wheelset centre height above the rail-top plane (m)
        and roll (rad, positive lifts the left wheel), track axes.
    wheel_radius : float or (n,) nominal radius r0, m.
    half_distance : float or (n,) half the lateral distance of the taping lines, m.

    Returns
    -------
    (n, 2) array, m.
    """
    base = np.asarray(vertical, dtype=float) - wheel_radius
    lift = np.asarray(half_distance, dtype=float) * np.sin(np.asarray(roll, dtype=float))
    out = np.empty(np.broadcast(base, lift).shape + (2,))
    np.add(base, lift, out=out[..., 0])
    np.subtract(base, lift, out=out[..., 1])
    return out


# --- the contact law for a scenario ------------------------------------------------------------------


def flange_height(profile):
    """Flange height of a wheel profile: depth of the flange tip below the taping line, m.

    The profile convention (railmodel.profiles.profile): ``z(0) = 0`` at the
    taping line, the flange at ``z < 0``, so the height is ``-min(z)``
    (28 mm for S1002, EN 13715).
    """
    return float(-np.min(profile.z))


def flangeway_clearance(table, station=0):
    """Lateral shift of first flange contact of the left wheel in a contact table, m.

    The smallest shift ``y >= 0`` at which the left wheel's flange slot is the
    touching zone (table gap 0); for S1002 on 60E1 at 1435 mm and 1360 mm
    about 6 mm.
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


def contact_setup(setup, shift_max=0.03, plain_rails=False):
    """Contact table and law parameters for every wheelset of a scenario's train.

    One table for the whole train: every vehicle must have the same wheelset
    geometry (profile, radius, flange back). The wheel profile is a shipped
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
    shift_max : float
        Lateral range of the table, m (flangeway clearance + derailment
        margin must lie inside it).
    plain_rails : bool
        The track's rail profile on both sides also for a turnout (the
        steady curving in its curve, :mod:`railmodel.curving`).

    Returns
    -------
    ContactSetup
    """
    from railmodel.config.loader import resolve
    from railmodel.contact.geometry import WheelRailPair
    from railmodel.contact.tables import build_contact_table, turnout_contact_table
    from railmodel.contact.wheelset import ContactMaterial, law_params
    from railmodel.profiles import load_profile, load_switch

    wheelsets = {(v.wheelset.wheel_profile, v.wheelset.nominal_wheel_radius, v.wheelset.flange_back_distance)
                 for v in setup.train.vehicles}
    if len(wheelsets) != 1:
        raise SimulationError(f"{setup.train.file}: the contact model takes one wheelset geometry for the "
                              f"whole train, the vehicles have {len(wheelsets)}: {sorted(wheelsets)}")
    ws = setup.train.vehicles[0].wheelset
    track = setup.track.config
    wheel = load_profile(ws.wheel_profile, kind="wheel")
    rail = load_profile(_track_file_path(setup, track.rail_profile), kind="rail")
    inclination = 1.0 / track.rail_inclination if track.rail_inclination > 0 else 0.0
    common = dict(inclination=inclination, gauge=track.gauge, flange_back=ws.flange_back_distance,
                  wheel_radius=ws.nominal_wheel_radius)
    material = ContactMaterial(friction=setup.scenario.wheel_rail_friction,
                               damping=setup.scenario.simulation.contact_damping)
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


# --- the run ------------------------------------------------------------------------------------------


@dataclass
class RunResult:
    """A finished (or derailed) run: the sampled outputs and the evaluation summary."""

    dataset: object  # xarray.Dataset
    summary: dict
    derailment: Optional[Derailment] = None
    stats: dict = field(default_factory=dict)


def solver_settings(time_step, duration, spectral_radius=SPECTRAL_RADIUS):
    """Exudyn settings of the implicit generalized-alpha run (no files, no visualisation)."""
    import exudyn as exu

    st = exu.SimulationSettings()
    ti = st.timeIntegration
    ti.endTime = duration
    ti.numberOfSteps = max(1, int(round(duration / time_step)))
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.adaptiveStep = True  # a failed Newton step is retried with half the step
    ti.minimumStepSize = time_step / 64
    # measured (docs/performance.md): 1e-1 against 1e-2 changes the maximum Y/Q by 0.2-0.4 % on the
    # turnout and curve cases (1e-2 against 1e-4: 0.2 %) and cuts the wall time by 30 %
    ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    ti.newton.absoluteTolerance = 1.0  # N, on residual forces of 1e4-1e5 N
    ti.newton.useModifiedNewton = True
    st.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    st.solution.file.write = False
    st.show.computationTime = False
    st.show.statistics = False
    return st


@dataclass(frozen=True)
class WheelLabels:
    """Labels of the wheels (2 per wheelset, left first) and wheelsets of a train."""

    vehicle: np.ndarray  # (n_wheels,)
    bogie: np.ndarray
    axle: np.ndarray
    side: tuple  # "left" | "right"
    wheelset: np.ndarray
    wheelset_bogie: np.ndarray  # (n_wheelsets,) index of each wheelset's bogie in ``bogies``
    bogies: np.ndarray  # (n_bogies, 2) vehicle and bogie (0 front, 1 rear) of each bogie, train order

    @classmethod
    def of(cls, wheelset_index):
        idx = np.asarray(wheelset_index, dtype=int).reshape(-1, 3)
        rep = np.repeat(idx, 2, axis=0)
        bogies, group = np.unique(idx[:, :2], axis=0, return_inverse=True)
        return cls(rep[:, 0], rep[:, 1], rep[:, 2], ("left", "right") * len(idx), np.repeat(np.arange(len(idx)), 2),
                   group.ravel(), bogies)


class _Recorder:
    """Preallocated output samples (filled at output times on converged states)."""

    def __init__(self, n_samples, n_wheelsets, n_patches, n_fields, probes):
        self.n = 0
        self.time = np.full(n_samples, np.nan)
        self.patches = np.full((n_samples, n_wheelsets, 2, n_patches, n_fields), np.nan)
        self.kin_array = np.full((n_samples, n_wheelsets, len(KINEMATICS)), np.nan)
        self.kin = {k: self.kin_array[..., i] for i, k in enumerate(KINEMATICS)}  # views by name
        self.effort = np.full(n_samples, np.nan)
        self.probes = probes
        self.probe_data = {}  # name -> (dimension, array (n_samples, size))

    def add(self, t, patches, kin, effort, mbs):
        """One sample: the contact object's ``patches`` and its ``kin`` array (n_wheelsets, len(KINEMATICS))."""
        i = self.n
        if i >= len(self.time):
            return
        self.time[i] = t
        self.patches[i] = patches
        self.kin_array[i] = kin
        self.effort[i] = effort
        for probe in self.probes:
            for name, (dim, value) in probe(mbs).items():
                value = np.asarray(value, dtype=float)
                if name not in self.probe_data:
                    self.probe_data[name] = (dim, np.full((len(self.time),) + value.shape, np.nan))
                self.probe_data[name][1][i] = value
        self.n += 1


def run_dynamic(mbs, contact, time_step, duration, output_rate, monitor, wheel_radius, half_distance,
                effort=None, probes=None, progress=False, description="simulating", reuse_structural_jacobian=True):
    """Integrate an assembled system with generalized-alpha, sampling outputs and watching for derailment.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        Assembled system containing ``contact``.
    contact : railmodel.model.contact_object.WheelRailContact
    time_step, duration, output_rate : float
        s, s, Hz.
    monitor : DerailmentMonitor
    wheel_radius, half_distance : float
        Nominal radius and half the taping-line distance, m (for the wheel rise).
    effort : railmodel.model.braking.EffortController, optional
        Sets the braking/traction torques before every step (its ``share``
        is recorded).
    probes : sequence of callable, optional
        ``probe(mbs) -> {name: (dimension, array)}``: extra outputs per sample
        (e.g. coupler forces along dimension ``"coupler"``).
    progress : bool
        Show a tqdm progress bar over simulated time.
    reuse_structural_jacobian : bool
        Newton Jacobian updates reuse the suspension's part and refresh the
        contact blocks (:class:`railmodel.model.newton_jacobian.ContactNewtonJacobian`,
        default); False: Exudyn assembles the whole Jacobian at every update
        (for checks). Without the contact object's own Jacobian
        (``contact.supplies_jacobian`` False) Exudyn's is always used.

    Returns
    -------
    recorder : _Recorder
    derailment : Derailment or None
    stats : dict
        ``steps``, ``force_calls``, ``jacobian_calls``, ``wall_s``, ``sim_time_s``,
        ``solver_message`` (Exudyn's error message of a failed solve, else
        empty), Exudyn's ``newton_iterations`` and ``jacobian_updates``, and
        ``structural_jacobian_updates`` (those of the updates that recomputed
        the suspension's part, :class:`ContactNewtonJacobian`; 0 without it).
    """
    import exudyn as exu

    indices = contact.coordinate_indices(mbs)
    dt_out = 1.0 / output_rate
    n_samples = int(math.floor(duration * output_rate + 1e-9)) + 1
    rec = _Recorder(n_samples, contact.n, contact.patches.shape[2], contact.patches.shape[3], probes or ())
    state = {"derailment": None, "next": 0.0, "steps": 0, "factor": 0.0, "t": 0.0}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=round(duration, 6), unit="s sim", desc=description, leave=False,
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")

    normal_force = contact.field_index["normal_force"]
    lateral, vertical, roll = (KINEMATICS.index(k) for k in ("lateral", "vertical", "roll"))

    def sample(t):
        contact.record(mbs, indices)  # fills contact.patches and the wheelset states
        kin = contact.kinematics_array
        rec.add(t, contact.patches, kin, state["factor"], mbs)
        normal = contact.patches[..., normal_force].sum(axis=-1)
        rise = wheel_rise(kin[:, vertical], kin[:, roll], wheel_radius, half_distance)
        found = monitor.check(t, kin[:, lateral], rise, normal)
        if found is None and contact.lost:
            found = Derailment(t, None, "wheelset off the track")
        if found is not None:
            state["derailment"] = found

    def pre_step(mbs_, t):
        if effort is not None:
            effort.prestep(mbs_, t)
            state["factor"] = effort.share
        return True

    def post_step(mbs_, t):
        state["steps"] += 1
        if bar is not None:
            bar.update(round(t - state["t"], 9))
        state["t"] = t
        if t >= state["next"] - 0.5 * time_step:
            sample(t)
            state["next"] += dt_out
        return state["derailment"] is None

    sample(0.0)
    state["next"] = dt_out
    mbs.SetPreStepUserFunction(pre_step)
    mbs.SetPostStepUserFunction(post_step)
    settings = solver_settings(time_step, duration)
    calls0 = (contact.force_calls, contact.jacobian_calls)
    wall0 = _time.perf_counter()
    ok = True
    newton = None
    message = ""
    if state["derailment"] is None:
        solver = exu.MainSolverImplicitSecondOrder()
        mbs.sys["dynamicSolver"] = solver  # newton_counts reads it
        if reuse_structural_jacobian and contact.supplies_jacobian:
            newton = ContactNewtonJacobian(mbs, contact)
            newton.install(solver)
        try:
            with exudyn_silent():
                ok = solver.SolveSystem(mbs, settings)  # False: Newton failed at the smallest step
        except (exu.InternalError, exu.SolverError) as err:  # e.g. a non-finite iteration matrix
            ok, message = False, str(err).strip()
    wall = _time.perf_counter() - wall0
    if bar is not None:
        bar.close()
    if not ok and state["derailment"] is None:
        state["derailment"] = Derailment(state["t"], None, "solver failure")
    stats = {"steps": state["steps"], "force_calls": contact.force_calls - calls0[0], "solver_message": message,
             "jacobian_calls": contact.jacobian_calls - calls0[1], "wall_s": wall,
             "sim_time_s": round(float(state["t"]), 9), **newton_counts(mbs),
             "structural_jacobian_updates": newton.structural_updates if newton is not None else 0}
    return rec, state["derailment"], stats


def newton_counts(mbs):
    """Newton iterations and Jacobian updates of the last dynamic solve of ``mbs`` (its solver in ``mbs.sys``)."""
    solver = mbs.sys.get("dynamicSolver")
    if solver is None:
        return {"newton_iterations": 0, "jacobian_updates": 0}
    return {"newton_iterations": int(solver.it.newtonStepsCount), "jacobian_updates": int(solver.it.newtonJacobiCount)}


def outputs_dataset(rec, contact, labels, attrs=None):
    """The recorded samples as an :class:`xarray.Dataset` (see module docstring)."""
    import xarray as xr

    n = rec.n
    t = rec.time[:n]
    fi = contact.field_index
    nws = contact.n
    p = rec.patches[:n].reshape(n, 2 * nws, contact.patches.shape[2], -1)  # (time, wheel, patch, field)
    coords = {
        "time": ("time", t, {"units": "s"}),
        "wheel": ("wheel", np.arange(2 * nws)),
        "patch": ("patch", list(PATCHES[:p.shape[2]])),
        "wheelset": ("wheelset", np.arange(nws)),
        "wheel_vehicle": ("wheel", labels.vehicle),
        "wheel_bogie": ("wheel", labels.bogie),
        "wheel_axle": ("wheel", labels.axle),
        "wheel_side": ("wheel", list(labels.side)),
        "wheel_wheelset": ("wheel", labels.wheelset),
        "wheelset_bogie": ("wheelset", labels.wheelset_bogie),
        "bogie": ("bogie", np.arange(len(labels.bogies))),
        "bogie_vehicle": ("bogie", labels.bogies[:, 0]),
        "bogie_bogie": ("bogie", labels.bogies[:, 1]),
    }
    units = {"normal_force": "N", "creep_force_long": "N", "creep_force_lat": "N", "Y": "N", "Q": "N",
             "x_contact": "m", "y_contact": "m", "y_wheel": "m", "contact_angle": "rad", "creepage_long": "1",
             "creepage_lat": "1", "spin": "1/m", "penetration": "m"}
    data = {}
    for name in WHEEL_SUMS:
        data[name] = (("time", "wheel"), p[..., fi[name]].sum(axis=-1), {"units": units[name]})
    from railmodel.evaluation import basis_series, y_q_ratio

    data["Y_Q"] = (("time", "wheel"), y_q_ratio(data["Y"][1], data["Q"][1]), {"units": "1"})
    bases = basis_series(data["Y"][1], data["Q"][1], labels.wheelset_bogie)
    data["wheelset_H"] = (("time", "wheelset"), bases.H,
                          {"units": "N", "long_name": "track-shift force SigmaY, track axes, + left"})
    data["wheelset_H_Q"] = (("time", "wheelset"), bases.H_Q,
                            {"units": "1", "long_name": "|SigmaY| / Q of the flanging wheel"})
    data["bogie_H"] = (("time", "bogie"), bases.bogie_H,
                       {"units": "N", "long_name": "mean SigmaY of the bogie's wheelsets, + left"})
    data["bogie_H_Q"] = (("time", "bogie"), bases.bogie_H_Q,
                         {"units": "1", "long_name": "|mean SigmaY| / mean Q of the flanging wheels"})
    for name in PATCH_OUTPUTS:
        data[f"patch_{name}"] = (("time", "wheel", "patch"), p[..., fi[name]], {"units": units[name]})
    kin_units = {"s": "m", "lateral": "m", "vertical": "m", "roll": "rad", "yaw": "rad", "speed": "m/s",
                 "spin": "rad/s"}
    for name, arr in rec.kin.items():
        data[f"wheelset_{name}"] = (("time", "wheelset"), arr[:n], {"units": kin_units[name]})
    data["effort_factor"] = (("time",), rec.effort[:n], {"units": "1"})
    for name, (dim, arr) in rec.probe_data.items():
        dims = ("time",) + ((dim,) if arr.ndim == 2 else ())
        data[name] = (dims, arr[:n])
    return xr.Dataset(data, coords=coords, attrs=dict(attrs or {}))


def seat_on_rails(mbs, model, contact, train_setup, gravity):
    """Lower every vehicle by the static approach of its wheels on the rails.

    The train is built with its wheels touching the rails (zero approach) and
    its suspension preloaded for the static loads; the elastic wheel-rail
    contact carries the axle load only after an approach of about 0.1 mm.
    Each vehicle is lowered rigidly (all 7 bodies, along the track normal at
    the wheelset) by the approach at which the contact force of its centred
    wheelset equals the axle load (vehicle weight / 4), found by root finding
    on the contact object's force; the run then starts in vertical static
    equilibrium instead of dropping onto the rails.

    With co-running track sections (the contact object's ``track_nodes``)
    each section starts in its static deflection under its axle load (its
    node's initial coordinates) and the vehicle is lowered by that
    deflection as well.

    Returns
    -------
    numpy.ndarray
        Approach per vehicle, m (the wheel-rail approach; without the track's deflection).
    """
    from scipy.optimize import brentq

    n, b = contact.n, contact.block
    zeros = np.zeros(b * n)
    start = zeros.copy()
    if contact.track_nodes is not None:
        start.reshape(n, b)[:, 6:] = [mbs.GetNodeParameter(t, "initialCoordinates") for t in contact.track_nodes]
    sag = -start.reshape(n, b)[:, 7] if b == 9 else np.zeros(n)  # downwards deflection of each section, m
    normals = np.array([contact.alignment.frame(s)[1][:, 2] for s in contact.s_guess])
    drops = []
    for vm, vehicle in zip(model.vehicles, train_setup.vehicles):
        k = int(np.flatnonzero(model.wheelset_index[:, 0] == vm.index)[0])
        axle_load = vehicle.mass * gravity / 4.0

        def excess(dz, k=k, axle_load=axle_load):
            q = start.copy()
            q[b * k:b * k + 3] = -(dz + sag[k]) * normals[k]
            f = contact.evaluate(q, zeros)
            return float(f[b * k:b * k + 3] @ normals[k]) - axle_load

        dz = brentq(excess, 0.0, 2e-3, xtol=1e-10)
        drops.append(dz)
        for node in vm.nodes.values():
            init = np.array(mbs.GetNodeParameter(node, "initialCoordinates"), dtype=float)
            init[:3] -= (dz + sag[k]) * normals[k]
            mbs.SetNodeParameter(node, "initialCoordinates", list(init))
    contact.evaluate(start, zeros)
    return np.array(drops)


# --- scenario level ----------------------------------------------------------------------------------


def _outer_side(alignment):
    """Side of the outer rail of the track's curve: the turn of the whole alignment ("left"/"right"/None)."""
    turn = alignment.heading(alignment.length) - alignment.heading(0.0)
    if abs(turn) < 1e-9:
        return None
    return "left" if turn < 0 else "right"


def simulate(setup, duration=None, progress=False, jacobian=True, curving=True):
    """Run a scenario: build, integrate, evaluate.

    Parameters
    ----------
    setup : railmodel.config.ScenarioSetup
        Scenario with its overrides applied (speed, braking, coupler).
    duration : float, optional
        Simulated time, s (default ``simulation.duration`` of the scenario).
    progress : bool
        tqdm progress bar.
    jacobian : bool
        Supply the contact object's block Jacobian (default; False for checks).
    curving : bool
        Add the steady-curving estimate and its DMC to the summary
        (:func:`railmodel.curving.curving_estimate`, default); it costs a
        relaxation run of 2 s and a Newton solve.

    Returns
    -------
    RunResult
    """
    import exudyn as exu

    from railmodel.contact.wheelset import PATCH_FIELDS, contact_law
    from railmodel.model.bodies import NodeStates
    from railmodel.model.braking import EffortController
    from railmodel.model.contact_object import WheelRailContact
    from railmodel.model.couplers import connector_forces
    from railmodel.scenario import assess_scenario
    from railmodel.model.settling import apply_equilibrium, curving_equilibrium
    from railmodel.model.track_section import SECTION_COORDINATES, add_track_sections
    from railmodel.model.train import GRAVITY, build_train

    wall0 = _time.perf_counter()
    sc = setup.scenario
    sim = sc.simulation
    duration = float(sim.duration if duration is None else duration)
    if not duration > 0:
        raise SimulationError(f"duration must be positive (s), got {duration}")
    # the table must cover the derailment limit; first flange contact of S1002/60E1 is near 6 mm
    cs = contact_setup(setup, shift_max=round(sim.derailment.lateral_margin + 0.015, 4))
    lateral_limit = flangeway_clearance(cs.table) + sim.derailment.lateral_margin
    if lateral_limit > cs.table.shift[-1]:
        raise SimulationError(f"contact table covers +-{cs.table.shift[-1] * 1e3:.1f} mm, less than the lateral "
                              f"derailment limit {lateral_limit * 1e3:.1f} mm: lower simulation.derailment.lateral_margin")
    alignment = setup.track.alignment
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    model = build_train(mbs, setup.train, alignment, s_front=sim.start_position, speed=sc.speed,
                        wheel_rail="external")
    # start in the quasi-static curving equilibrium of the suspension (railmodel.model.settling)
    apply_equilibrium(mbs, model, curving_equilibrium(setup.train, alignment, sim.start_position, sc.speed, GRAVITY))
    sections = None
    if sim.track_model == "co_running":
        axle_loads = [setup.train.vehicles[v].mass * GRAVITY / 4.0 for v in model.wheelset_index[:, 0]]
        sections = add_track_sections(mbs, axle_loads, setup.track.config.support)
    contact = WheelRailContact(mbs, model.wheelset_nodes, alignment, contact_law, cs.params, jacobian=jacobian,
                               fields=PATCH_FIELDS, n_patches=cs.table.zones.shape[3],
                               track_nodes=None if sections is None else sections.nodes)
    seat_on_rails(mbs, model, contact, setup.train, GRAVITY)
    mbs.Assemble()

    start = sim.effort_start
    if start.trigger == "position" and start.vehicle >= len(model.vehicles):
        raise SimulationError(f"{setup.file}: simulation.effort_start.vehicle = {start.vehicle}, the train has "
                              f"{len(model.vehicles)} vehicles (0 = first)")
    effort = EffortController(model, alignment, sc.braking_coefficient, sc.traction_coefficient, start,
                              sc.wheel_rail_friction, GRAVITY)

    carbodies = NodeStates(mbs, [v.carbody_node for v in model.vehicles])

    def train_probe(mbs_):
        """Carbody states and coupler connector forces of a sample (the outputs follow in train_outputs)."""
        c, c_t = carbodies.coordinates()
        out = {"carbody_coordinates": ("vehicle", c), "carbody_velocities": ("vehicle", c_t)}
        if model.couplers:
            out["connector_forces"] = ("connector", connector_forces(mbs_, model.couplers))
        if sections is not None:
            track = contact.track_displacements(contact.state(mbs_, indices)[0])
            for i, name in enumerate(SECTION_COORDINATES):
                out[f"track_{name}"] = ("wheelset", track[:, i])
        return out

    indices = contact.coordinate_indices(mbs)
    labels = WheelLabels.of(model.wheelset_index)
    monitor = DerailmentMonitor(lateral_limit, flange_height(cs.wheel_profile), sim.derailment.lift_off_time)
    rec, derailment, stats = run_dynamic(
        mbs, contact, sim.time_step, duration, sim.output_rate, monitor, cs.wheel_radius,
        cs.half_distance, effort=effort if effort.loads else None,
        probes=[train_probe], progress=progress,
        description=sc.name)
    train_outputs(rec, model, alignment)
    attrs = {"scenario": sc.name, "scenario_file": str(setup.file), "speed_m_s": sc.speed,
             "braking_coefficient": sc.braking_coefficient, "traction_coefficient": sc.traction_coefficient,
             "coupler": sc.coupler, "time_step_s": sim.time_step, "output_rate_hz": sim.output_rate,
             "contact_table": cs.table.description, "solver": "Exudyn generalized-alpha",
             "effort_start_s": -1.0 if effort.start_time is None else float(effort.start_time),
             "track_model": sim.track_model}
    ds = outputs_dataset(rec, contact, labels, attrs)
    for name, unit in zip(SECTION_COORDINATES, ("m", "m", "rad")):
        if f"track_{name}" in ds:
            ds[f"track_{name}"].attrs.update(units=unit, long_name=f"{name} displacement of the co-running track "
                                                                    f"section under the wheelset")
    s_front = sim.start_position + np.linspace(0.0, sc.speed * max(stats["sim_time_s"], 1e-3), 201)
    qs = assess_scenario(setup, s_front=s_front)
    stats["solve_wall_s"] = stats["wall_s"]
    stats["wall_s"] = _time.perf_counter() - wall0
    stats["dof"] = int(model.dof)
    estimate = None
    if curving:
        from railmodel.curving import curving_estimate

        estimate = curving_estimate(setup)
    summary = summarise(ds, setup, derailment, stats, qs, _outer_side(alignment), estimate)
    return RunResult(ds, summary, derailment, stats)


def train_outputs(rec, model, alignment):
    """Vehicle and coupler outputs from the recorded carbody states and connector forces (in place).

    Replaces the raw samples of ``simulate``'s train probe in
    ``rec.probe_data`` with ``vehicle_s``, ``vehicle_lateral`` (carbody
    centre projected onto the centre-line, m), ``vehicle_speed`` (along the
    track, m/s) and, with couplers, ``coupler_force`` (N, + tension),
    ``coupler_angle_front``, ``coupler_angle_rear`` (rad), all samples at
    once: the projection starts from the mean track position of each
    vehicle's wheelsets in the same sample (as the contact object last
    projected them).
    """
    from railmodel.model.bodies import poses
    from railmodel.model.couplers import coupler_outputs

    n = rec.n
    c = rec.probe_data.pop("carbody_coordinates")[1][:n]
    c_t = rec.probe_data.pop("carbody_velocities")[1][:n]
    pos, rot, vel, _ = poses(c, c_t)
    points = pos.reshape(-1, 3)
    vehicle = np.asarray(model.wheelset_index)[:, 0]  # vehicle of each wheelset
    count = np.bincount(vehicle, minlength=len(model.vehicles))
    guess = np.array([np.bincount(vehicle, weights=row, minlength=len(model.vehicles)) for row in rec.kin["s"][:n]])
    proj = alignment.project(points, s_guess=(guess / count).ravel())
    shape = pos.shape[:2]
    speed = np.einsum("ni,ni->n", proj.rotation[:, :, 0], vel.reshape(-1, 3))
    rec.probe_data.update(vehicle_s=("vehicle", np.asarray(proj.s).reshape(shape)),
                          vehicle_lateral=("vehicle", np.asarray(proj.lateral).reshape(shape)),
                          vehicle_speed=("vehicle", speed.reshape(shape)))
    if model.couplers:
        out = coupler_outputs(model.couplers, rec.probe_data.pop("connector_forces")[1][:n], pos, rot)
        rec.probe_data.update(coupler_force=("coupler", out[..., 0]), coupler_angle_front=("coupler", out[..., 1]),
                              coupler_angle_rear=("coupler", out[..., 2]))


def summarise(ds, setup, derailment, stats, quasi_static, outer_side, curving=None):
    """The JSON summary of a run (see railmodel simulate --help).

    Samples before ``simulation.settling_time`` are left out (unless the run
    is too short to hold a Y/Q window after it: then all are evaluated;
    ``evaluated_from_s`` says which). ``max_Y_Q``
    after the 50 ms rule, ``max_Y_Q_raw``, ``max_Y_N`` over all wheels; the governing wheel; the quasi-static Y/Q of the same train,
    track, speed and effort over the run's train positions; DMC; Nadal's
    limit; wheel unloading against 60 %; derailment; times; one entry per
    wheel.

    The net-force bases (:mod:`railmodel.evaluation`): ``max_H_N`` and
    ``max_H_Q`` per wheelset (track-shift force SigmaY, and SigmaY over the
    flanging wheel's Q), ``max_bogie_H_N`` and ``max_bogie_H_Q`` per bogie
    (the quantity eqs. (4)-(5) estimate), after the 50 ms rule; ``dmc_H``
    and ``dmc_bogie`` over ``quasi_static_Y_Q``; EN 14363's 2 m sliding
    means ``max_Y_Q_2m`` and ``max_H_N_2m``; ``prudhomme_limit_N`` and
    ``track_shift_ratio`` (2 m SigmaY over the limit) of the wheelset with
    the largest ratio; ``bogies``, one entry per bogie (:func:`bogie_entries`).
    ``max_chatter_s`` and ``total_chatter_s`` (and each wheel's ``chatter_s``):
    :func:`railmodel.evaluation.chatter_time`, a diagnostic of the contact model.
    ``curving`` (:func:`railmodel.curving.curving_estimate`) adds
    ``curving_Y_Q``, ``curving_wheel``, ``curving_note`` and ``dmc_curving``
    (``max_Y_Q`` over ``curving_Y_Q``, the per-wheel basis); None when not
    computed.
    """
    from railmodel.evaluation import (UNLOADING_LIMIT, chatter_time, dynamic_multiplication_coefficient,
                                      evaluate_wheels, nadal_margin)
    from railmodel.model.train import GRAVITY

    sc = setup.scenario
    t = ds["time"].values
    dt = 1.0 / sc.simulation.output_rate
    vehicles = setup.train.vehicles
    Q0 = np.array([vehicles[v].mass * GRAVITY / 8.0 for v in ds["wheel_vehicle"].values])
    settle = sc.simulation.settling_time
    if not (len(t) and t[-1] >= settle + sc.simulation.y_q_window):
        settle = 0.0  # a run too short to leave out the settling phase (short test runs) is evaluated whole
    start = int(np.searchsorted(t, settle - 0.5 * dt))
    window = sc.simulation.y_q_window
    ev = evaluate_wheels(dt, ds["Y"].values, ds["Q"].values, Q0, window=window, start=start)
    bases = evaluate_bases(ds, dt, window, start, Q0)
    chatter = chatter_time(ds["Q"].values[start:], dt)
    sides = [str(x) for x in ds["wheel_side"].values]
    wheels = []
    for w in range(ds.sizes["wheel"]):
        wheels.append({
            "vehicle": int(ds["wheel_vehicle"].values[w]), "bogie": int(ds["wheel_bogie"].values[w]),
            "axle": int(ds["wheel_axle"].values[w]), "side": sides[w], "outer": sides[w] == outer_side,
            "max_Y_N": _num(ev.max_Y_N[w]), "max_Q_N": _num(ev.max_Q_N[w]), "max_Y_Q": _num(ev.max_Y_Q[w]),
            "max_Y_Q_raw": _num(ev.max_Y_Q_raw[w]), "unloading": _num(ev.unloading[w]),
            "chatter_s": float(chatter[w]),
        })
    g = ev.governing_wheel
    qs_yq = float(quasi_static.governing.Y_Q)
    max_h_q, max_bogie_h_q = _nanmax(bases["H_Q"].sustained), _nanmax(bases["bogie_H_Q"].sustained)
    shift = bases["H_N"].mean_2m / bases["prudhomme_limit_N"]
    ws_shift = int(np.nanargmax(np.where(np.isfinite(shift), shift, -np.inf))) if np.isfinite(shift).any() else None
    max_yq = ev.max_sustained
    limit, margin = nadal_margin(max_yq, sc.assessment.flange_angle_deg, sc.assessment.nadal_friction)
    summary = {
        "scenario": sc.name,
        "speed_kmh": sc.speed * KMH,
        "braking": sc.braking_coefficient,
        "traction": sc.traction_coefficient,
        "coupler": sc.coupler,
        "max_Y_Q": _num(max_yq),
        "max_Y_Q_raw": _nanmax(ev.max_Y_Q_raw),
        "max_Y_N": _nanmax(ev.max_Y_N),
        "governing_wheel": dict(wheels[g], wheel=g) if g >= 0 else None,
        "quasi_static_Y_Q": qs_yq,
        "quasi_static_wheel": {"vehicle": quasi_static.governing.vehicle, "bogie": quasi_static.governing.bogie,
                               "side": quasi_static.governing.side},
        "dmc": _num(dynamic_multiplication_coefficient(max_yq, qs_yq)),
        "max_H_N": _nanmax(bases["H_N"].sustained),
        "max_H_Q": max_h_q,
        "max_bogie_H_N": _nanmax(bases["bogie_H_N"].sustained),
        "max_bogie_H_Q": max_bogie_h_q,
        "dmc_H": None if max_h_q is None else _num(dynamic_multiplication_coefficient(max_h_q, qs_yq)),
        "dmc_bogie": None if max_bogie_h_q is None else _num(dynamic_multiplication_coefficient(max_bogie_h_q, qs_yq)),
        **_curving_keys(curving, max_yq),
        "max_Y_Q_2m": _nanmax(bases["Y_Q"].mean_2m),
        "max_H_N_2m": _nanmax(bases["H_N"].mean_2m),
        "prudhomme_limit_N": None if ws_shift is None else float(bases["prudhomme_limit_N"][ws_shift]),
        "track_shift_ratio": None if ws_shift is None else float(shift[ws_shift]),
        "nadal_limit": limit,
        "margin_to_nadal": _num(margin),
        "max_unloading": _nanmax(ev.unloading),
        "max_chatter_s": float(chatter.max(initial=0.0)),
        "total_chatter_s": float(chatter.sum()),
        "unloading_limit": UNLOADING_LIMIT,
        "y_q_window_s": sc.simulation.y_q_window,
        "evaluated_from_s": settle,
        "derailed": derailment is not None,
        "derailment": None if derailment is None else {
            "time_s": derailment.time, "cause": derailment.cause, "value": _num(derailment.value),
            "solver_message": stats.get("solver_message", ""),
            "wheel": None if derailment.wheel is None else dict(wheels[derailment.wheel], wheel=derailment.wheel)},
        "sim_time_s": stats["sim_time_s"],
        "wall_s": stats["wall_s"],
        "steps": stats["steps"],
        "dof": stats.get("dof"),
        "bogies": bogie_entries(ds, bases),
        "wheels": wheels,
    }
    return summary


def _curving_keys(curving, max_yq):
    """The summary's steady-curving keys from :func:`railmodel.curving.curving_estimate` (or None)."""
    from railmodel.evaluation import dynamic_multiplication_coefficient

    curving = curving or {"curving_Y_Q": None, "curving_wheel": None, "curving_note": "not computed"}
    yq = curving["curving_Y_Q"]
    return dict(curving, dmc_curving=None if yq is None else _num(dynamic_multiplication_coefficient(max_yq, yq)))


def evaluate_bases(ds, dt, window, start, Q0):
    """The run's maxima on the three bases (:mod:`railmodel.evaluation`), from sample ``start`` on.

    Returns a dict of :class:`railmodel.evaluation.BasisEvaluation` per
    quantity: ``Y_Q`` and ``Y_N`` per wheel, ``H_N`` and ``H_Q`` per
    wheelset, ``bogie_H_N`` and ``bogie_H_Q`` per bogie (maxima of the
    magnitude after the 50 ms rule ``window``, raw, and of EN 14363's 2 m
    sliding mean over the wheelsets' track positions), and
    ``prudhomme_limit_N`` per wheelset (alpha = 1, locomotives and passenger
    vehicles).
    """
    from railmodel.evaluation import bogie_means, evaluate_series, prudhomme_limit

    cut = slice(start, None)
    s = ds["wheelset_s"].values[cut]
    bogie_s = bogie_means(s, ds["wheelset_bogie"].values)
    wheel_s = np.repeat(s, 2, axis=1)
    out = {"Y_Q": evaluate_series(ds["Y_Q"].values[cut], dt, wheel_s, window, magnitude=False),
           "Y_N": evaluate_series(ds["Y"].values[cut], dt, wheel_s, window, magnitude=False),
           "H_N": evaluate_series(ds["wheelset_H"].values[cut], dt, s, window),
           "H_Q": evaluate_series(ds["wheelset_H_Q"].values[cut], dt, s, window),
           "bogie_H_N": evaluate_series(ds["bogie_H"].values[cut], dt, bogie_s, window),
           "bogie_H_Q": evaluate_series(ds["bogie_H_Q"].values[cut], dt, bogie_s, window)}
    out["prudhomme_limit_N"] = prudhomme_limit(np.asarray(Q0)[0::2])
    return out


def bogie_entries(ds, bases):
    """One summary entry per bogie: its figures on the three bases (maxima over its wheels and wheelsets).

    ``max_Y_Q``, ``max_Y_N`` (per wheel), ``max_H_Q``, ``max_H_N`` (per
    wheelset), ``max_bogie_H_Q``, ``max_bogie_H_N`` (the bogie mean) after
    the 50 ms rule; ``max_Y_Q_2m``, ``max_H_N_2m`` of EN 14363's 2 m sliding
    mean; ``prudhomme_limit_N`` of its wheelsets.
    """
    wheelset_bogie = ds["wheelset_bogie"].values
    wheel_bogie = np.repeat(wheelset_bogie, 2)
    entries = []
    for b in range(ds.sizes["bogie"]):
        w, k = wheel_bogie == b, wheelset_bogie == b
        entries.append({
            "vehicle": int(ds["bogie_vehicle"].values[b]), "bogie": int(ds["bogie_bogie"].values[b]),
            "max_Y_Q": _nanmax(bases["Y_Q"].sustained[w]), "max_Y_N": _nanmax(bases["Y_N"].sustained[w]),
            "max_H_Q": _nanmax(bases["H_Q"].sustained[k]), "max_H_N": _nanmax(bases["H_N"].sustained[k]),
            "max_bogie_H_Q": _num(bases["bogie_H_Q"].sustained[b]),
            "max_bogie_H_N": _num(bases["bogie_H_N"].sustained[b]),
            "max_Y_Q_2m": _nanmax(bases["Y_Q"].mean_2m[w]), "max_H_N_2m": _nanmax(bases["H_N"].mean_2m[k]),
            "prudhomme_limit_N": _nanmax(bases["prudhomme_limit_N"][k]),
        })
    return entries


def _nanmax(x):
    """Largest finite entry for JSON, None if there is none (no sample evaluated)."""
    x = np.asarray(x, dtype=float)
    return float(x[np.isfinite(x)].max()) if np.isfinite(x).any() else None


def _num(x):
    """A float for JSON (None for NaN/inf)."""
    x = float(x)
    return x if math.isfinite(x) else None


def write_results(result, out_dir):
    """Write ``outputs.nc`` (NetCDF, scipy engine) and ``summary.json`` into ``out_dir``; returns both paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    nc = out / "outputs.nc"
    tmp = out / "outputs.nc.tmp"
    result.dataset.to_netcdf(tmp, engine="scipy")
    tmp.replace(nc)
    js = out / "summary.json"
    js.write_text(json.dumps(result.summary, indent=2) + "\n")
    return nc, js
