"""The runner layer: everything that drives Exudyn for a run of the train model.

- :func:`solver_settings`: the implicit generalized-alpha settings of every run;
- :func:`run_dynamic`: the time integration of an assembled train with its
  contact object, sampling the outputs on converged steps (:class:`_Recorder`)
  and watching for derailment (:class:`DerailmentMonitor`);
- :func:`seat_on_rails`: the train lowered onto the rails by its wheels'
  static approach;
- :func:`newton_counts`: Exudyn's Newton statistics of the last solve;
- :func:`linearize` and :func:`tangent_stiffness`: the train's ``M``, ``K``,
  ``D`` on straight track for the eigenmodes (:mod:`railmodel.modes`).

The orchestration of a scenario's run (set-up, evaluation, summary) is
:mod:`railmodel.simulation`'s; the steady-curving solve (:mod:`railmodel.curving`)
and the static settling (:mod:`railmodel.model.settling`) use the same settings.
"""

import math
import time as _time
from dataclasses import dataclass
from typing import Optional

import exudyn as exu
import numpy as np

from railmodel.model import exudyn_silent
from railmodel.model.contact_object import KINEMATICS
from railmodel.model.newton_jacobian import ContactNewtonJacobian
from railmodel.model.train import build_train

#: generalized-alpha spectral radius at infinity: damps the high-frequency contact modes that the step does not
#: resolve (the two-layer track's rails, 18.6 kg each laterally, on the stiff flange contact); 0.6 against 0.8:
#: 6 % fewer Newton iterations in the turnout case, max Y/Q -0.04 % (docs/performance.md)
SPECTRAL_RADIUS = 0.6
#: Newton relative tolerance: the residual of a step is reduced by this factor (Exudyn: relativeTolerance).
#: 1e-2: on the two-layer track at steel's contact damping, the flange impacts of a train started in the curve
#: (its wheelsets centred) passed 1e-1 unconverged and ran away within 0.1-0.15 s at 40-70 km/h (flange climb,
#: lateral jump); 1e-2 holds at 30-70 km/h for 10 % more iterations in the turnout case (docs/performance.md)
NEWTON_RELATIVE_TOLERANCE = 1e-2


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



def solver_settings(time_step, duration, spectral_radius=SPECTRAL_RADIUS):
    """Exudyn settings of the implicit generalized-alpha run (no files, no visualisation)."""

    st = exu.SimulationSettings()
    ti = st.timeIntegration
    ti.endTime = duration
    ti.numberOfSteps = max(1, int(round(duration / time_step)))
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.adaptiveStep = True  # a failed Newton step is retried with half the step
    ti.minimumStepSize = time_step / 64
    # measured on the rigid track (docs/performance.md): 1e-2 against 1e-4 changes the maximum Y/Q by 0.2 %
    ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    ti.newton.absoluteTolerance = 1.0  # N, on residual forces of 1e4-1e5 N
    ti.newton.useModifiedNewton = True
    st.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    st.solution.file.write = False
    st.show.computationTime = False
    st.show.statistics = False
    return st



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
                effort=None, probes=None, progress=False, description="simulating", reuse_structural_jacobian=True,
                snapshots=()):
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
    snapshots : sequence of float
        Times (s, increasing) at which the system's ODE2 coordinates and
        velocities are copied, at the first step that reaches each; a run
        that ends before a time (a derailment) has none for it.

    Returns
    -------
    recorder : _Recorder
    derailment : Derailment or None
    stats : dict
        ``steps``, ``force_calls``, ``jacobian_calls``, ``wall_s``, ``sim_time_s``,
        ``solver_message`` (Exudyn's error message of a failed solve, else
        empty), Exudyn's ``newton_iterations`` and ``jacobian_updates``, and
        ``structural_jacobian_updates`` (those of the updates that recomputed
        the suspension's part, :class:`ContactNewtonJacobian`; 0 without it),
        ``snapshots``: ``(q, q_t)`` at each time of ``snapshots`` the run
        reached.
    """

    pending = list(snapshots)
    if any(b <= a for a, b in zip(pending, pending[1:])):
        raise ValueError(f"snapshot times must increase, got {pending}")
    indices = contact.coordinate_indices(mbs)
    dt_out = 1.0 / output_rate
    n_samples = int(math.floor(duration * output_rate + 1e-9)) + 1
    rec = _Recorder(n_samples, contact.n, contact.patches.shape[2], contact.patches.shape[3], probes or ())
    state = {"derailment": None, "next": 0.0, "steps": 0, "factor": 0.0, "t": 0.0}
    taken = []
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
        while pending and t >= pending[0] - 0.5 * time_step:
            pending.pop(0)
            sd = mbs_.systemData
            taken.append((np.array(sd.GetODE2Coordinates()), np.array(sd.GetODE2Coordinates_t())))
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
             "structural_jacobian_updates": newton.structural_updates if newton is not None else 0,
             "snapshots": taken}
    return rec, state["derailment"], stats


def newton_counts(mbs):
    """Newton iterations and Jacobian updates of the last dynamic solve of ``mbs`` (its solver in ``mbs.sys``)."""
    solver = mbs.sys.get("dynamicSolver")
    if solver is None:
        return {"newton_iterations": 0, "jacobian_updates": 0}
    return {"newton_iterations": int(solver.it.newtonStepsCount), "jacobian_updates": int(solver.it.newtonJacobiCount)}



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


# --- the eigenmode solve: the linearised train (railmodel.modes) ------------------------------------


class StraightTrack:
    """Tangent track along global X: the frame the eigenmodes are computed on."""

    def frame(self, s):
        return np.array([s, 0.0, 0.0]), np.eye(3)

    def curvature(self, s):
        return 0.0

    def cant(self, s):
        return 0.0

    def heading(self, s):
        return 0.0


def linearize(train_setup, speed=0.0):
    """Build the train held on straight track and return ``M, K, D`` and the train model."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    train = build_train(mbs, train_setup, StraightTrack(), s_front=0.0, speed=speed, wheel_rail="springs")
    mbs.Assemble()
    M, _, D = mbs.ComputeLinearizedSystem()
    return np.asarray(M), tangent_stiffness(mbs), np.asarray(D), train, (sc, mbs)


def tangent_stiffness(mbs, step=1e-6):
    """Tangent stiffness ``K = -d f / d q`` of an assembled system at its current coordinates.

    Central differences of Exudyn's ODE2 right-hand side ``f`` (all forces
    but inertia), ``2 n`` evaluations, coordinates perturbed by ``step``
    (m or rad; rotation vectors additively, which is the Lie-group increment
    at the zero rotation of the straight train at rest). The coordinates are
    restored afterwards.
    """
    solver = exu.MainSolverStatic()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False  # no solution/ folder in the user's working directory
    with exudyn_silent():  # its banner would land in the --json output
        solver.InitializeSolver(mbs, settings)
    q0 = np.array(mbs.systemData.GetODE2Coordinates())
    n = len(q0)

    def rhs(q):
        mbs.systemData.SetODE2Coordinates(q.tolist())
        solver.ComputeODE2RHS(mbs)
        return np.array(solver.GetSystemResidual())[:n]

    K = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = step
        K[:, j] = -(rhs(q0 + e) - rhs(q0 - e)) / (2.0 * step)
    mbs.systemData.SetODE2Coordinates(q0.tolist())
    return K
