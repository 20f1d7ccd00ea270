"""The one-object wheel-rail coupling in Exudyn, on a stand-in contact law.

The stand-in (linear springs at the two nominal contact points, viscous
longitudinal creep) is chosen so that every expected value is analytic; the
real contact library plugs into the same law interface
(railmodel.model.contact_object module docstring).
"""

import json
import os
import subprocess
import sys

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
from numba import njit
from scipy.spatial.transform import Rotation

from railmodel.model.contact_object import (
    N_FIELDS, PATCH_FIELDS, WheelRailContact, bound_kernels, spread_order, thread_params, wheel_sums,
)
from railmodel.track import Alignment

G = 9.81
MASS = 1500.0  # kg, wheelset-like
INERTIA = (800.0, 100.0, 800.0)  # kg m^2
R0 = 0.46  # m, wheel radius
L = 1.5  # m, lateral distance of the contact points
#: stand-in law parameters: k_y, k_z (N/m), c_y, c_z (N s/m), creep coefficient (N) per wheel
KY, KZ, CY, CZ, F11 = 2e6, 1e8, 2e4, 2e5, 8e6
PARAMS = np.array([KY, KZ, CY, CZ, F11, R0, L])


@njit
def spring_law(params, k, s, curvature, cant, lateral, vertical, A, v, w, force, moment, patches):
    """Linear springs at the wheels' lowest points against fixed rail points at (+-l/2, 0).

    Per wheel: the contact point is the lowest point of the running circle (radius r0,
    centre l/2 along the axle from the wheelset centre); vertical and lateral springs with
    dampers there, longitudinal viscous creep -f11 v_x / V (V = forward speed) of the
    wheel's material point at the contact.
    """
    ky, kz, cy, cz, f11, r0, l = params[0], params[1], params[2], params[3], params[4], params[5], params[6]
    speed = max(abs(v[0]), 0.1)
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        a = A[:, 1]  # axle direction, track axes
        down = np.array([a[2] * a[0], a[2] * a[1], a[2] * a[2] - 1.0])  # -(e_z - (e_z . a) a)
        down /= np.sqrt(down[0] ** 2 + down[1] ** 2 + down[2] ** 2)
        r = sg * l / 2 * a + r0 * down  # centre -> contact point
        p = np.array([r[0], lateral + r[1], vertical + r[2]])
        vc = np.array([v[0] + w[1] * r[2] - w[2] * r[1],
                       v[1] + w[2] * r[0] - w[0] * r[2],
                       v[2] + w[0] * r[1] - w[1] * r[0]])
        f = np.array([-f11 * vc[0] / speed, -ky * (p[1] - sg * l / 2) - cy * vc[1], -kz * p[2] - cz * vc[2]])
        for i in range(3):
            force[i] += f[i]
        moment[0] += r[1] * f[2] - r[2] * f[1]
        moment[1] += r[2] * f[0] - r[0] * f[2]
        moment[2] += r[0] * f[1] - r[1] * f[0]
        rec = patches[side, 0]
        rec[0] = f[2]  # normal force
        rec[1] = f[0]
        rec[2] = f[1]
        rec[3] = -sg * f[1]  # Y: force on the rail, towards the field side
        rec[4] = f[2]  # Q
        rec[5] = p[0]
        rec[6] = p[1]
        rec[9] = vc[0] / speed
        rec[10] = vc[1] / speed
        for j in range(1, patches.shape[1]):
            patches[side, j, 0] = 0.0


def straight(length=400.0):
    return Alignment.from_segments([{"type": "tangent", "length": length}])


def left_curve():
    # 50 m straight then a 260 m left arc (the study's radius, docs/method.md section 3)
    return Alignment.from_segments([{"type": "tangent", "length": 50.0},
                                    {"type": "arc", "length": 300.0, "radius": 260.0, "direction": "left"}])


def static_height():
    """Centre height where the two vertical springs carry the weight: r0 - m g / (2 kz)."""
    return R0 - MASS * G / (2 * KZ)


def wheelset_system(alignment, s0=20.0, lateral=0.0, yaw=0.0, speed=0.0, spin=True, jacobian=True, law=spring_law):
    """One free wheelset (rotation-vector Lie-group node) with gravity and the contact object (``law``)."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    origin, rot = alignment.frame(s0)
    pos = origin + rot @ np.array([0.0, lateral, static_height()])
    heading = alignment.heading(s0)
    nu = Rotation.from_euler("z", heading + yaw).as_rotvec()
    omega = [0.0, speed / R0 if spin else 0.0, 0.0]
    vel = rot @ np.array([speed, 0.0, 0.0])
    node = mbs.AddNode(eii.NodeRigidBodyRotVecLG(referenceCoordinates=list(pos) + list(nu),
                                                 initialVelocities=list(vel) + omega))
    mbs.AddObject(eii.ObjectRigidBody(mass=MASS, inertia=list(INERTIA) + [0, 0, 0], nodeNumber=node))
    marker = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))
    mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0, 0, -MASS * G]))
    contact = WheelRailContact(mbs, [node], alignment, law, PARAMS, fields=PATCH_FIELDS, n_patches=2,
                               s_start=[s0], jacobian=jacobian)
    mbs.Assemble()
    return sc, mbs, node, contact


def solve(sc, mbs, t_end=0.5, h=1e-3):
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = t_end
    settings.timeIntegration.numberOfSteps = int(round(t_end / h))
    settings.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ok = mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    assert ok
    return mbs


def test_static_load_sums_to_weight():
    """At rest in the static position each wheel carries m g / 2 (analytic), and no lateral force."""
    sc, mbs, node, contact = wheelset_system(straight())
    solve(sc, mbs, t_end=0.2)
    patches = contact.record(mbs, contact.coordinate_indices(mbs))
    Y, Q, N = wheel_sums(patches)
    np.testing.assert_allclose(Q[0], [MASS * G / 2] * 2, rtol=1e-6)
    np.testing.assert_allclose(Y[0], [0.0, 0.0], atol=1e-6)
    assert contact.force_calls > 0


def test_frame_and_signs_in_a_curve():
    """In the left 260 m arc, a wheelset 5 mm left of the centre-line is pushed back right.

    Lateral springs 2 ky in series with nothing: resultant force = -2 ky * 5 mm along the
    track's lateral axis (global direction from Alignment.frame), acting r0 below the centre:
    a roll torque -2 ky d r0 about the body's x axis (body axes = track axes here); the left wheel pushes its rail outwards (Y > 0), the right one pulls its
    rail (Y < 0) with the same magnitude ky * 5 mm.
    """
    al = left_curve()
    s0, d = 150.0, 5e-3
    sc, mbs, node, contact = wheelset_system(al, s0=s0, lateral=d)
    q = np.zeros(6)
    f = contact.evaluate(q, np.zeros(6))
    _, rot = al.frame(s0)
    np.testing.assert_allclose(f[:3], rot[:, 1] * (-2 * KY * d) + rot[:, 2] * (2 * KZ * (R0 - static_height())),
                               rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(f[3:], [-2 * KY * d * R0, 0.0, 0.0], rtol=1e-9, atol=1e-6)
    Y, Q, _ = wheel_sums(contact.patches)
    np.testing.assert_allclose(Y[0], [KY * d, -KY * d], rtol=1e-9)
    np.testing.assert_allclose(contact.track_positions(), [s0], atol=1e-9)
    kin = contact.kinematics()  # the wheelset state the law saw, track axes
    np.testing.assert_allclose([kin["s"][0], kin["lateral"][0], kin["vertical"][0], kin["roll"][0], kin["yaw"][0]],
                               [s0, d, static_height(), 0.0, 0.0], atol=1e-9)


def test_kinematics_yaw_and_speed():
    """A wheelset yawed 2 mrad against the arc's tangent, rolling at 10 m/s: the kernel reads yaw
    2e-3 rad (A = Rz(heading + yaw), track frame Rz(heading)), speed 10 m/s, spin 10/r0 (exact, 1e-9)."""
    al = left_curve()
    sc, mbs, node, contact = wheelset_system(al, s0=150.0, yaw=2e-3, speed=10.0)
    _, rot = al.frame(150.0)
    qt = np.concatenate([rot @ [10.0, 0.0, 0.0], [0.0, 10.0 / R0, 0.0]])
    contact.evaluate(np.zeros(6), qt)
    kin = contact.kinematics()
    np.testing.assert_allclose([kin["yaw"][0], kin["speed"][0], kin["spin"][0]], [2e-3, 10.0, 10.0 / R0], atol=1e-9)


def test_jacobian_against_central_differences():
    """The user Jacobian blocks equal independent central differences of the force.

    Rotations: the generalized coordinate whose rotation is A exp(eps e_j) is found with
    scipy's rotation-vector code, so the check is independent of the kernel's perturbation.
    Tolerance: 1e-4 relative to the largest entry of each block (forward differences with
    eps = 1e-8 against central ones).
    """
    al = left_curve()
    sc, mbs, node, contact = wheelset_system(al, s0=150.0, lateral=3e-3, yaw=2e-3, speed=10.0)
    rng = np.random.default_rng(1)
    q = np.concatenate([rng.normal(0, 1e-3, 3), rng.normal(0, 1e-2, 3)])
    qt = np.concatenate([[10.0, 0.05, -0.02], [0.1, 10.0 / R0 * 1.01, 0.03]])
    dq, dv = np.zeros((1, 6, 6)), np.zeros((1, 6, 6))
    _, jacobian_blocks = bound_kernels(contact.law)
    jacobian_blocks(thread_params(contact.params), contact.table, q, qt, contact.ref, contact.s_guess.copy(),
                    1e-8, 1e-8, 1e-6, dq, dv, np.zeros((1, 2, 2, N_FIELDS)), spread_order(1))
    A = Rotation.from_rotvec(contact.ref[0, 3:] + q[3:])
    num_q, num_v = np.zeros((6, 6)), np.zeros((6, 6))
    for j in range(6):
        h = 1e-6
        if j < 3:
            qp, qm = q.copy(), q.copy()
            qp[j] += h
            qm[j] -= h
        else:
            e = np.zeros(3)
            e[j - 3] = h
            qp, qm = q.copy(), q.copy()
            qp[3:] = (A * Rotation.from_rotvec(e)).as_rotvec() - contact.ref[0, 3:]
            qm[3:] = (A * Rotation.from_rotvec(-e)).as_rotvec() - contact.ref[0, 3:]
        num_q[:, j] = (contact.evaluate(qp, qt) - contact.evaluate(qm, qt)) / (2 * h)
        vp, vm = qt.copy(), qt.copy()
        vp[j] += 1e-4
        vm[j] -= 1e-4
        num_v[:, j] = (contact.evaluate(q, vp) - contact.evaluate(q, vm)) / 2e-4
    for user, num in ((dq[0], num_q), (dv[0], num_v)):
        scale = np.abs(num).max()
        np.testing.assert_allclose(user, num, atol=1e-4 * scale)


def test_rolling_wheelset_with_and_without_user_jacobian():
    """A wheelset rolling at 10 m/s with a 2 mm lateral offset: the offset decays
    (lateral springs), the forward speed is kept (spin consistent, no creep), and the
    trajectory with the user Jacobian equals the one with Exudyn's numerical Jacobian
    (same equations, only Newton's matrix differs: tolerance 1e-6 m)."""
    results = []
    for jac in (True, False):
        sc, mbs, node, contact = wheelset_system(straight(), s0=20.0, lateral=2e-3, speed=10.0, jacobian=jac)
        solve(sc, mbs, t_end=0.5)
        results.append((mbs.GetNodeOutput(node, exu.OutputVariableType.Position),
                        mbs.GetNodeOutput(node, exu.OutputVariableType.Velocity), contact))
    (p1, v1, c1), (p2, v2, c2) = results
    assert c1.jacobian_calls > 0 and c2.jacobian_calls == 0
    np.testing.assert_allclose(p1, p2, atol=1e-6)
    assert p1[0] == pytest.approx(20.0 + 5.0, abs=1e-3)  # 0.5 s at 10 m/s
    assert v1[0] == pytest.approx(10.0, rel=1e-4)
    assert abs(p1[1]) < 2e-3 * 0.2  # lateral offset decayed (critically damped spring of ~6 Hz)


def test_record_reuses_the_converged_evaluation():
    """After a converged step, record() takes the outputs of the force function's last call (made at the
    final state of the step) instead of evaluating again: they must equal a fresh evaluation of the
    current state exactly (same kernel, same inputs), and a changed state must be evaluated afresh."""
    sc, mbs, node, contact = wheelset_system(straight(), lateral=0.002, speed=10.0)
    solve(sc, mbs, t_end=0.05)
    indices = contact.coordinate_indices(mbs)
    q, q_t = contact.state(mbs, indices)
    assert contact._last_state is not None and np.array_equal(contact._last_state[0], q)
    recorded = contact.record(mbs, indices).copy()
    kin = contact.kinematics()
    contact.evaluate(q, q_t)
    np.testing.assert_array_equal(recorded, contact.patches)
    for name, value in contact.kinematics().items():
        np.testing.assert_array_equal(kin[name], value)
    q2 = q.copy()
    q2[1] += 1e-4  # 0.1 mm sideways: not the last call's state
    mbs.systemData.SetODE2Coordinates(list(np.asarray(mbs.systemData.GetODE2Coordinates()) + np.eye(6)[1] * 1e-4))
    moved = contact.record(mbs, indices).copy()
    contact.evaluate(q2, q_t)
    np.testing.assert_array_equal(moved, contact.patches)
    assert not np.array_equal(moved, recorded)


def test_patch_fields_have_one_definition():
    """The contact-law interface's fields are the start of the shipped law's (railmodel.contact.fields), and a
    run's Dataset takes each patch variable's unit and meaning from that registry."""
    from railmodel.contact import fields
    from railmodel.contact.wheelset import PATCH_FIELDS as LAW_FIELDS

    assert PATCH_FIELDS == LAW_FIELDS[:N_FIELDS] == fields.INTERFACE
    assert LAW_FIELDS == fields.PATCH_FIELDS and len(set(LAW_FIELDS)) == len(LAW_FIELDS)
    assert {fields.UNITS[n] for n in ("normal_force", "Y", "Q")} == {"N"} and fields.UNITS["spin"] == "1/m"


THREADS_SCRIPT = r"""
import json
import numba
import numpy as np
from scipy.spatial.transform import Rotation
from railmodel.bench import benchmark_states
from railmodel.contact.geometry import WheelRailPair
from railmodel.contact.tables import build_contact_table
from railmodel.contact.wheelset import N_PATCH_FIELDS, ContactMaterial, law_params
from railmodel.model.contact_object import all_generalized_forces, spread_order, thread_params
from railmodel.profiles import load_profile
from railmodel.track import Alignment

n = 32
track = Alignment.from_segments([{"type": "tangent", "length": 100.0}]).table
pair = WheelRailPair(load_profile("S1002"), load_profile("60E1"))
result = {}
for model in ("hertz", "kik_piotrowski"):
    material = ContactMaterial(normal_contact=model)
    table = build_contact_table(pair, shift_max=0.008, E_star=material.contact_modulus)
    s, lateral, vertical, A, v, w = benchmark_states(table, n)
    ref = np.zeros((n, 6))
    ref[:, 0] = 10.0 + 2.5 * np.arange(n)
    q, qt = np.zeros((n, 6)), np.zeros((n, 6))
    q[:, 1], q[:, 2], q[:, 3:] = lateral, vertical, Rotation.from_matrix(A).as_rotvec()
    qt[:, :3], qt[:, 3:] = v, np.einsum("kji,kj->ki", A, w)  # angular velocity in body axes
    params = thread_params(law_params(table, material))
    forces = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        for _ in range(50):  # the threads busy at once (a first call may find the second thread asleep)
            out = np.zeros(6 * n)
            all_generalized_forces(params, track, q.ravel(), qt.ravel(), ref, ref[:, 0].copy(), out,
                                   np.zeros((n, 2, 2, N_PATCH_FIELDS)), np.zeros((n, 7)), spread_order(n))
            forces.append(out.reshape(n, 6))
    result[model] = [all(np.array_equal(forces[0], f) for f in forces), float(forces[0][:, 2].min())]
print(json.dumps(result))
"""


def test_forces_do_not_depend_on_the_number_of_threads(tmp_path):
    """The kernels share the wheelsets among numba's threads; each wheelset's force is computed by one thread
    alone, so 1 and 2 threads give the same forces bit for bit (both normal contact models, 32 wheelsets
    over tread and flange contact, 50 calls each). Run in a process of its own with 2 threads (test workers
    have one)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    run = subprocess.run([sys.executable, "-c", THREADS_SCRIPT], env=env, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    result = json.loads(run.stdout.strip().splitlines()[-1])
    for model, (same, least_vertical) in result.items():
        assert same, model
        assert least_vertical > 2e4, model  # every wheelset pressed onto the rails (0.1 mm approach)
