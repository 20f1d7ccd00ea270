"""All wheel-rail forces of a train in ONE Exudyn object with its own Jacobian.

One zero-mass ``ObjectGenericODE2`` spans every wheelset node of the train
(rotation-vector Lie-group rigid-body nodes, 6 coordinates each). Its
``forceUserFunction(mbs, t, itemNumber, q, q_t)`` makes one call into a
compiled (numba) kernel that, for every wheelset,

1. builds the wheelset pose from the node coordinates (``q`` excludes the
   reference values; the rotation is that of the rotation vector
   ``reference + q``) and its velocity (``q_t``: global translational
   velocity, angular velocity in body axes, as Exudyn's Lie-group node has it);
2. projects the wheelset centre onto the track centre-line
   (:func:`railmodel.track.alignment.project_point`, warm-started from the
   last call) and expresses pose and velocity in the track frame there;
3. calls the *contact law* (the contact library's run-time kernel), which
   returns the resultant wheel-rail force and moment on the wheelset in track
   axes and fills the per-wheel, per-patch outputs;
4. returns the generalized force: the global force followed by the torque in
   body axes (the rotational rows of a Lie-group node are body-fixed).

Its ``jacobianUserFunction`` returns the 6 x 6 blocks per wheelset (the force
on one wheelset depends only on that wheelset: the track is fixed) by forward
differences, all wheelsets perturbed at once, the rotations as
``A exp(eps e_j)`` (the Lie-group tangent, the direction Exudyn's solver
increments), as one sparse matrix. See docs/performance.md (the probe measurements) for why this
coupling is the fast one (about 2x the linear-spring floor with
generalized-alpha).

The wheelsets are shared among numba's threads (``NUMBA_NUM_THREADS``,
``numba.set_num_threads``): each thread has its own copy of the law's work
arrays (:func:`thread_params`) and each wheelset is computed by one thread
alone, so the forces are the same bit for bit whatever the number of
threads. A sweep's workers take a share of the cores each
(:mod:`railmodel.sweep.executor`).

The per-wheel/per-patch outputs (normal and creep forces, Y, Q, contact
positions, creepages, ...) are *not* stored during Newton iterations: the
simulation runner calls :meth:`WheelRailContact.record` at output times only,
on the converged state.

The contact law interface
-------------------------
A law is a numba-compiled function ::

    law(params, k, s, curvature, cant, lateral, vertical, A, v, w, force, moment, patches)

``params``
    any numba-compatible object (tuple of arrays...) holding the law's data;
``k``
    wheelset index (0 .. n-1, train order);
``s, curvature, cant``
    track arc length (m), curvature (1/m, positive left) and cant angle (rad)
    at the foot point of the wheelset centre;
``lateral, vertical``
    position of the wheelset centre in the canted track frame, m (left, up);
``A`` (3, 3)
    wheelset orientation in track axes (columns: wheelset axes);
``v, w`` (3,)
    wheelset centre velocity and angular velocity in track axes, m/s, rad/s;
``force, moment`` (3,), written by the law
    resultant wheel-rail force on the wheelset and its moment about the
    wheelset centre, track axes, N and N m;
``patches`` (2, n_patches, n_fields), written by the law
    side 0 = left wheel (track +y), 1 = right wheel; fields
    :data:`PATCH_FIELDS` first (a law may add more after them); an unused
    patch has ``normal_force = 0``.

Sign conventions of the outputs: ``Y`` is the lateral force of the wheel on
the rail in track axes, positive towards that wheel's field side (left wheel:
+y, right wheel: -y); ``Q`` the vertical force of the wheel on the rail,
positive down. These are the conventions of :mod:`railmodel.evaluation`.
"""

import functools
import types
from math import atan2, cos, sin, sqrt

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import numba
from numba import get_thread_id, njit, prange
from numba.core import types as nb_types
from numba.experimental import structref

from railmodel.contact.fields import INTERFACE
from railmodel.contact.wheelset import contact_law
from railmodel.model.bodies import rotation_vector_matrix
from railmodel.track.alignment import project_point, track_rotation

#: per-patch output fields of the contact-law interface, in the order of the last axis of ``patches``
#: (railmodel.contact.fields: names, units, meanings)
PATCH_FIELDS = INTERFACE
N_FIELDS = len(PATCH_FIELDS)
FIELD = {name: i for i, name in enumerate(PATCH_FIELDS)}

#: wheelset states in track axes written by the kernel (:meth:`WheelRailContact.kinematics`)
KINEMATICS = ("s", "lateral", "vertical", "roll", "yaw", "speed", "spin")

#: forward-difference steps of the Jacobian: translations (m), rotations (rad), velocities (m/s, rad/s)
EPS_POSITION = 1e-8
EPS_ROTATION = 1e-8
EPS_VELOCITY = 1e-6


@structref.register
class ThreadParamsType(nb_types.StructRef):
    """numba type of :class:`ThreadParams`."""

    def preprocess_fields(self, fields):
        return tuple((name, nb_types.unliteral(typ)) for name, typ in fields)


class ThreadParams(structref.StructRefProxy):
    """A contact law's ``params``, a copy per numba thread (:func:`thread_params`): ``copies``, a tuple.

    numba's parallel loops cannot take a tuple of mixed types, which a law's
    ``params`` usually is; this reference to them they can.
    """

    def __new__(cls, copies):
        return structref.StructRefProxy.__new__(cls, copies)


structref.define_proxy(ThreadParams, ThreadParamsType, ["copies"])


def thread_params(params, threads=None):
    """``params`` of a contact law for its calls from ``threads`` threads at once (default: numba's most).

    Each thread gets its own copy of every writable array (a law's work
    arrays); read-only arrays (the law's data) are shared. numba's most is
    the larger of its configured and its running thread count: where
    ``NUMBA_NUM_THREADS`` is set after numba started (a Dask worker's
    environment), the two differ.
    """
    def copy(x):
        if isinstance(x, np.ndarray):
            return x.copy() if x.flags.writeable else x
        if isinstance(x, tuple):
            return tuple(copy(item) for item in x)
        return x

    return ThreadParams(tuple(copy(params) for _ in range(threads or most_threads())))


def most_threads():
    """The larger of numba's configured and running thread counts (:func:`thread_params`)."""
    return max(numba.config.NUMBA_NUM_THREADS, numba.get_num_threads())


@njit(cache=True)
def _rotate_body(A, axis, eps, out):
    """``out = A exp(eps e_axis)``: a body-fixed rotation increment about axis 0, 1 or 2."""
    c = cos(eps)
    s = sin(eps)
    i = (axis + 1) % 3
    j = (axis + 2) % 3
    for r in range(3):
        out[r, axis] = A[r, axis]
        out[r, i] = c * A[r, i] + s * A[r, j]
        out[r, j] = -s * A[r, i] + c * A[r, j]


@njit(cache=True)
def wheelset_generalized_force(params, table, k, pos, A, v, w_body, track, s_guess, out, patches, work, kin):
    """Generalized wheel-rail force on one wheelset node (global force, body torque) and its track section.

    Parameters
    ----------
    params
        The contact law's data (module docstring); the law is the module's
        ``contact_law`` (:func:`bound_kernels`).
    table : numpy.ndarray
        :attr:`railmodel.track.Alignment.table`.
    k : int
        Wheelset index.
    pos : (3,) global position of the wheelset centre, m.
    A : (3, 3) global orientation of the wheelset.
    v : (3,) global velocity of the centre, m/s.
    w_body : (3,) angular velocity in body axes, rad/s.
    track : (6,) the co-running track section under the wheelset (:func:`projected_force`), zeros for a
        rigid track.
    s_guess : (n,) warm starts of the projection (updated in place), m.
    out : (6,) or (9,) written: global force (N) then torque in body axes (N m); with 9 entries
        also the generalized forces on the track section (:func:`projected_force`).
    patches : (2, n_patches, N_FIELDS) written by the law.
    work : (4, 3, 3) scratch.
    kin : (7,) written: the wheelset state in track axes, :data:`KINEMATICS` order.

    Returns
    -------
    bool
        False if the centre cannot be projected onto the centre-line.
    """
    s, lat, vert, x0, y0, th, kap, cant = project_point(table, pos[0], pos[1], pos[2], s_guess[k])
    if s != s:  # NaN: no foot point
        for i in range(out.shape[0]):
            out[i] = 0.0
        return False
    s_guess[k] = s
    track_rotation(th, cant, work[0])
    projected_force(params, k, s, lat, vert, kap, cant, work[0], A, v, w_body, track, out, patches, work, kin)
    return True


@njit(cache=True)
def projected_force(params, k, s, lat, vert, kap, cant, R, A, v, w_body, track, out, patches, work, kin):
    """:func:`wheelset_generalized_force` at a known foot point (``s`` to ``cant``, track rotation ``R``).

    The Jacobian reuses one projection for all perturbations that leave the
    wheelset centre where it is (rotations, velocities).

    The co-running track section under the wheelset, ``track = (y, z, phi,
    y_t, z_t, phi_t)``, is displaced by ``(y, z)`` (m, left and up in the
    canted track frame) and rolled by ``phi`` (rad, about the track x axis
    through the displaced centre-line point at rail-top level); the law sees
    the wheelset's pose and velocity relative to the section, in the
    section's axes (the rail material moves with it), and the section takes
    the reaction: with ``out`` of 9 entries, ``out[6:9]`` are its generalized
    forces (N, N, N m: lateral, vertical, roll).
    """
    At = work[1]  # R^T A, then relative to the track section
    for i in range(3):
        for j in range(3):
            At[i, j] = R[0, i] * A[0, j] + R[1, i] * A[1, j] + R[2, i] * A[2, j]
    vt = work[2, 0]
    wt = work[2, 1]
    ft = work[2, 2]
    mt = work[3, 0]
    for i in range(3):
        vt[i] = R[0, i] * v[0] + R[1, i] * v[1] + R[2, i] * v[2]
        wt[i] = At[i, 0] * w_body[0] + At[i, 1] * w_body[1] + At[i, 2] * w_body[2]
        ft[i] = 0.0
        mt[i] = 0.0
    kin[0] = s
    kin[1] = lat
    kin[2] = vert
    kin[3] = atan2(At[2, 1], At[1, 1])
    kin[4] = atan2(-At[0, 1], sqrt(At[1, 1] ** 2 + At[2, 1] ** 2))
    kin[5] = vt[0]
    kin[6] = w_body[1]
    # relative to the track section: position, velocity of the centre and angular velocity, rotated by -phi
    dy = lat - track[0]
    dz = vert - track[1]
    c = cos(track[2])
    sn = sin(track[2])
    vy = vt[1] - track[3] + track[5] * dz
    vz = vt[2] - track[4] - track[5] * dy
    vt[1] = c * vy + sn * vz
    vt[2] = -sn * vy + c * vz
    wt[0] -= track[5]
    wy = wt[1]
    wt[1] = c * wy + sn * wt[2]
    wt[2] = -sn * wy + c * wt[2]
    for j in range(3):
        ay = At[1, j]
        At[1, j] = c * ay + sn * At[2, j]
        At[2, j] = -sn * ay + c * At[2, j]
    contact_law(params, k, s, kap, cant, c * dy + sn * dz, -sn * dy + c * dz, At, vt, wt, ft, mt, patches)
    # back to track axes
    fy = ft[1]
    ft[1] = c * fy - sn * ft[2]
    ft[2] = sn * fy + c * ft[2]
    my = mt[1]
    mt[1] = c * my - sn * mt[2]
    mt[2] = sn * my + c * mt[2]
    for j in range(3):
        ay = At[1, j]
        At[1, j] = c * ay - sn * At[2, j]
        At[2, j] = sn * ay + c * At[2, j]
    for i in range(3):
        out[i] = R[i, 0] * ft[0] + R[i, 1] * ft[1] + R[i, 2] * ft[2]
        # torque in body axes: A^T R m_t = At^T m_t
        out[3 + i] = At[0, i] * mt[0] + At[1, i] * mt[1] + At[2, i] * mt[2]
    if out.shape[0] == 9:
        out[6] = -ft[1]
        out[7] = -ft[2]
        out[8] = -(mt[0] + dy * ft[2] - dz * ft[1])


@njit(cache=True)
def _node_state(q, qt, ref, k, stride, pos, A, v, w, track):
    """Wheelset ``k``'s pose and velocity, and its track section's state (zeros for a rigid track)."""
    b = stride * k
    for i in range(3):
        pos[i] = ref[k, i] + q[b + i]
        v[i] = qt[b + i]
        w[i] = qt[b + 3 + i]
    for i in range(3):
        track[i] = q[b + 6 + i] if stride == 9 else 0.0
        track[3 + i] = qt[b + 6 + i] if stride == 9 else 0.0
    rotation_vector_matrix(ref[k, 3] + q[b + 3], ref[k, 4] + q[b + 4], ref[k, 5] + q[b + 5], A)


def spread_order(n, threads=None):
    """The order in which the kernels' parallel loop takes the ``n`` wheelsets (numba's threads by default).

    numba gives each of its ``T`` threads a block of the loop: block ``c``
    holds wheelsets ``c, c + T, c + 2 T, ...``, so that each thread's
    wheelsets spread over the train (those in a switch, the costly ones,
    lie together). The forces do not depend on the order.
    """
    threads = threads or numba.get_num_threads()
    return np.concatenate([np.arange(c, n, threads) for c in range(threads)])


@njit(cache=True, parallel=True)
def all_generalized_forces(params, table, q, qt, ref, s_guess, out, patches, kin, order):
    """Generalized wheel-rail forces of every wheelset and track section (the object's force vector).

    ``params`` the law's :class:`ThreadParams`; ``q, qt`` (b n,) the object's
    coordinates without reference values and velocities, ``b`` = 6 per
    wheelset (rigid track) or 9 (the wheelset's 6 and its track section's
    3); ``ref`` (n, 6) the wheelsets' reference coordinates; ``out`` (b n,)
    written; ``patches`` (n, 2, n_patches, N_FIELDS) and ``kin`` (n, 7)
    written; ``order`` the wheelsets in the order of the parallel loop
    (:func:`spread_order`). Returns the number of wheelsets that could not be
    projected onto the track (0 normally). The wheelsets are shared among
    numba's threads; each writes its own outputs, so the result does not
    depend on the number of threads.
    """
    n = ref.shape[0]
    stride = q.shape[0] // n
    threads = len(params.copies)
    pos = np.empty((threads, 3))
    v = np.empty((threads, 3))
    w = np.empty((threads, 3))
    A = np.empty((threads, 3, 3))
    track = np.empty((threads, 6))
    work = np.empty((threads, 4, 3, 3))
    lost = 0
    for i in prange(n):
        k = order[i]
        t = get_thread_id()
        _node_state(q, qt, ref, k, stride, pos[t], A[t], v[t], w[t], track[t])
        if not wheelset_generalized_force(params.copies[t], table, k, pos[t], A[t], v[t], w[t], track[t], s_guess,
                                          out[stride * k:stride * (k + 1)], patches[k], work[t], kin[k]):
            lost += 1
    return lost


@njit(cache=True, parallel=True)
def jacobian_blocks(params, table, q, qt, ref, s_guess, eps_pos, eps_rot, eps_vel, dq, dv, patches, order):
    """Blocks ``d f / d q`` and ``d f / d q_t`` of every wheelset (and its track section), forward differences.

    Translations are perturbed by ``eps_pos`` (m), rotations as
    ``A exp(eps_rot e_j)`` (body axes, the Lie-group increment), velocities
    (global translational, body angular) by ``eps_vel``; a track section's
    displacements by ``eps_pos`` (its roll by ``eps_rot``) and its rates by
    ``eps_vel``. ``dq``, ``dv`` (n, b, b), b = 6 or 9 as in
    :func:`all_generalized_forces`, are written (row: force component,
    column: coordinate). ``params`` the law's :class:`ThreadParams`; the
    wheelsets are shared among numba's threads (:func:`all_generalized_forces`).
    """
    for i in prange(order.size):
        k = order[i]
        _wheelset_jacobian(params.copies[get_thread_id()], table, q, qt, ref, k, s_guess, eps_pos, eps_rot, eps_vel,
                           dq, dv, patches)


@njit(cache=True)
def _wheelset_jacobian(params, table, q, qt, ref, k, s_guess, eps_pos, eps_rot, eps_vel, dq, dv, patches):
    """Wheelset ``k``'s blocks of :func:`jacobian_blocks`."""
    stride = dq.shape[1]
    pos = np.empty(3)
    v = np.empty(3)
    w = np.empty(3)
    A = np.empty((3, 3))
    Ap = np.empty((3, 3))
    track = np.empty(6)
    tp = np.empty(6)
    work = np.empty((4, 3, 3))
    f0 = np.empty(stride)
    f1 = np.empty(stride)
    x = np.empty(3)
    kin = np.empty(7)
    R0 = np.empty((3, 3))
    _node_state(q, qt, ref, k, stride, pos, A, v, w, track)
    s0, lat, vert, x0, y0, th, kap, cant = project_point(table, pos[0], pos[1], pos[2], s_guess[k])
    if s0 != s0:  # no foot point: no force, no stiffness
        dq[k] = 0.0
        dv[k] = 0.0
        return
    s_guess[k] = s0
    track_rotation(th, cant, R0)
    pk = patches[k]
    projected_force(params, k, s0, lat, vert, kap, cant, R0, A, v, w, track, f0, pk, work, kin)
    for j in range(stride):
        # position-level column j: a translation moves the foot point, a rotation does not
        if j < 3:
            for i in range(3):
                x[i] = pos[i]
            x[j] += eps_pos
            wheelset_generalized_force(params, table, k, x, A, v, w, track, s_guess, f1, pk, work, kin)
            s_guess[k] = s0
            h = eps_pos
        elif j < 6:
            _rotate_body(A, j - 3, eps_rot, Ap)
            projected_force(params, k, s0, lat, vert, kap, cant, R0, Ap, v, w, track, f1, pk, work, kin)
            h = eps_rot
        else:
            tp[:] = track
            h = eps_pos if j < 8 else eps_rot
            tp[j - 6] += h
            projected_force(params, k, s0, lat, vert, kap, cant, R0, A, v, w, tp, f1, pk, work, kin)
        for i in range(stride):
            dq[k, i, j] = (f1[i] - f0[i]) / h
        # velocity-level column j
        if j < 3:
            for i in range(3):
                x[i] = v[i]
            x[j] += eps_vel
            projected_force(params, k, s0, lat, vert, kap, cant, R0, A, x, w, track, f1, pk, work, kin)
        elif j < 6:
            for i in range(3):
                x[i] = w[i]
            x[j - 3] += eps_vel
            projected_force(params, k, s0, lat, vert, kap, cant, R0, A, v, x, track, f1, pk, work, kin)
        else:
            tp[:] = track
            tp[j - 3] += eps_vel
            projected_force(params, k, s0, lat, vert, kap, cant, R0, A, v, w, tp, f1, pk, work, kin)
        for i in range(stride):
            dv[k, i, j] = (f1[i] - f0[i]) / eps_vel


@functools.lru_cache(maxsize=None)
def bound_kernels(law):
    """The force and Jacobian kernels (:func:`all_generalized_forces`, :func:`jacobian_blocks`) calling ``law``.

    The kernels call the law by its global name ``contact_law``, so that
    numba resolves it at compile time and caches them (a law passed as an
    argument is a run-time address, which numba cannot cache, and costs a
    type lookup of some 20 us on every call from Python). For the library's
    law these are the module's own kernels; for another law, copies of them
    whose globals name it, compiled once per law and process and not cached.
    """
    if law is contact_law:
        return all_generalized_forces, jacobian_blocks
    namespace = dict(globals(), contact_law=law)
    for kernel in (projected_force, wheelset_generalized_force, _wheelset_jacobian, all_generalized_forces,
                   jacobian_blocks):
        name = kernel.py_func.__name__
        namespace[name] = njit(types.FunctionType(kernel.py_func.__code__, namespace, name),
                               parallel=kernel.targetoptions.get("parallel", False))
    return namespace["all_generalized_forces"], namespace["jacobian_blocks"]


class WheelRailContact:
    """The train's wheel-rail forces as one Exudyn ``ObjectGenericODE2`` (see module doc).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system; the object is added to it.
    nodes : sequence of int
        Wheelset node numbers (rotation-vector Lie-group rigid-body nodes), train order.
    alignment : railmodel.track.Alignment
        Track centre-line.
    law : numba dispatcher
        Contact law (module docstring).
    params : object
        The law's data, passed through to every call.
    n_patches : int, default 2
        Contact patches per wheel the law may fill (2: tread and flange).
    s_start : array_like, optional
        Track positions of the wheelsets at the start, m (warm start of the
        projection); by default the nearest centre-line sample.
    jacobian : bool, default True
        Supply the block Jacobian (False: Exudyn differentiates the object
        numerically, 2 n + 1 force calls; for checks only).
    fields : sequence of str
        The law's per-patch fields, exactly those it writes (the compiled law
        indexes the patch array without bounds checks: a shorter list would
        let it write past the array); a law may write more fields than
        :data:`PATCH_FIELDS`, which must come first and in that order.
    track_nodes : sequence of int, optional
        One co-running track section node per wheelset (3 coordinates:
        lateral, vertical, roll; :mod:`railmodel.model.track_section`): the
        object then spans wheelset and section nodes, wheelset ``k``'s 6
        coordinates followed by its section's 3, and the section takes the
        reaction of the wheel-rail forces (:func:`projected_force`). None: a
        rigid track.

    Attributes
    ----------
    object_number : exudyn.ObjectIndex
    patches : numpy.ndarray, shape (n, 2, n_patches, len(fields))
        Per-wheel, per-patch outputs of the last :meth:`record` or :meth:`evaluate`.
    """

    def __init__(self, mbs, nodes, alignment, law, params, *, fields, n_patches=2, s_start=None, jacobian=True,
                 track_nodes=None):
        if tuple(fields[:N_FIELDS]) != PATCH_FIELDS:
            raise ValueError(f"a contact law's patch fields must start with {PATCH_FIELDS}")
        self.fields = tuple(fields)
        self.field_index = {name: i for i, name in enumerate(self.fields)}
        self.wheelset_nodes = [int(n) for n in nodes]
        self.n = len(self.wheelset_nodes)
        self.track_nodes = None if track_nodes is None else [int(n) for n in track_nodes]
        if self.track_nodes is not None and len(self.track_nodes) != self.n:
            raise ValueError(f"one track section node per wheelset: {self.n} wheelsets, {len(self.track_nodes)} nodes")
        #: coordinates of the object per wheelset: its node's 6, and its track section's 3
        self.block = 6 if self.track_nodes is None else 9
        self.nodes = (self.wheelset_nodes if self.track_nodes is None else
                      [n for pair in zip(self.wheelset_nodes, self.track_nodes) for n in pair])
        self.alignment = alignment
        self.table = alignment.table
        self.law = law
        self.params = params
        self._thread_count = most_threads()
        self._thread_params = thread_params(params, self._thread_count)
        self._orders = {}
        self._forces, self._jacobian = bound_kernels(law)
        self.ref = np.ascontiguousarray(
            [mbs.GetNodeParameter(n, "referenceCoordinates") for n in self.wheelset_nodes], dtype=float)
        if self.ref.shape != (self.n, 6):
            raise ValueError("every wheelset node must have 6 coordinates (rigid-body node with rotation vector)")
        init = np.array([mbs.GetNodeParameter(n, "initialCoordinates") for n in self.wheelset_nodes], dtype=float)
        start = self.ref[:, :3] + init[:, :3]
        if s_start is None:
            s_start = alignment.nearest_sample(start)
        self.s_guess = np.ascontiguousarray(np.broadcast_to(np.asarray(s_start, dtype=float), (self.n,))).copy()
        self.patches = np.zeros((self.n, 2, n_patches, len(self.fields)))
        self._scratch = np.zeros_like(self.patches)  # written by the force function only
        self._jacobian_scratch = np.zeros_like(self.patches)
        self._last_state = None  # (q, q_t) of the force function's last call, whose outputs _scratch holds
        b = self.block
        ndof = self._ndof = b * self.n
        self._force = np.zeros(ndof)
        self._kin = np.zeros((self.n, len(KINEMATICS)))
        self._kin_scratch = np.zeros_like(self._kin)
        self._dq = np.zeros((self.n, b, b))
        self._dv = np.zeros((self.n, b, b))
        self.lost = 0  # wheelsets that left the track's projection domain in the last call
        empty = exu.MatrixContainer()
        empty.SetWithSparseMatrix(np.zeros((0, 3)), ndof, ndof, useDenseMatrix=False)
        # block pattern of the Jacobian: b x b entries per wheelset
        blk = np.arange(b)
        rows = (b * np.arange(self.n)[:, None, None] + blk[None, :, None] + 0 * blk[None, None, :]).ravel()
        cols = (b * np.arange(self.n)[:, None, None] + 0 * blk[None, :, None] + blk[None, None, :]).ravel()
        self._rows, self._cols = rows.astype(float), cols.astype(float)
        self.object_number = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=self.nodes,
            massMatrix=empty,
            forceUserFunction=self._force_function,
            jacobianUserFunction=self._jacobian_function if jacobian else 0,
            visualization=eii.VObjectGenericODE2(show=False),
        ))
        self.force_calls = 0
        self.jacobian_calls = 0
        #: while True, the object reports no Jacobian to Exudyn (the structural part of the Newton
        #: Jacobian is being computed: railmodel.model.newton_jacobian)
        self.jacobian_left_out = False
        self.supplies_jacobian = bool(jacobian)

    # -- Exudyn user functions ------------------------------------------------------------

    def _force_function(self, mbs, t, itemNumber, q, q_t):
        self.force_calls += 1
        # Exudyn passes lists; fromiter converts them 4x faster than asarray
        state = np.fromiter(q, float, self._ndof), np.fromiter(q_t, float, self._ndof)
        self.lost = self._forces(self._thread_params, self.table, *state, self.ref, self.s_guess,
                                 self._force, self._scratch, self._kin_scratch, self._order())
        self._last_state = state
        return self._force

    def _jacobian_function(self, mbs, t, itemNumber, q, q_t, fODE2, fODE2_t):
        jac = exu.MatrixContainer()
        if self.jacobian_left_out:
            jac.SetWithSparseMatrix(np.zeros((0, 3)), self._ndof, self._ndof, useDenseMatrix=False)
            return jac
        dq, dv = self.jacobian_blocks(np.fromiter(q, float, self._ndof), np.fromiter(q_t, float, self._ndof))
        values = (-fODE2 * dq - fODE2_t * dv).ravel()
        nz = values != 0.0  # Exudyn's sparse triplets may not hold zeros
        jac.SetWithSparseMatrix(np.column_stack([self._rows[nz], self._cols[nz], values[nz]]),
                                self._ndof, self._ndof, useDenseMatrix=False)
        return jac

    def jacobian_blocks(self, q, q_t):
        """Per wheelset ``d f / d q`` and ``d f / d q_t`` (n, b, b) of the generalized force at ``q``, ``q_t``.

        ``q`` (no reference values) and ``q_t`` as the force function gets
        them (b n,; b = :attr:`block`); rows are force components, columns
        coordinates; the arrays are reused by the next call.
        """
        self.jacobian_calls += 1
        self._jacobian(self._thread_params, self.table, q, q_t, self.ref, self.s_guess,
                       EPS_POSITION, EPS_ROTATION, EPS_VELOCITY, self._dq, self._dv, self._jacobian_scratch,
                       self._order())
        return self._dq, self._dv

    # -- outputs ------------------------------------------------------------------------------

    def evaluate(self, q, q_t):
        """Forces and per-patch outputs at node coordinates ``q`` (no reference) and velocities ``q_t``.

        Returns the generalized force vector (b n,; b = :attr:`block`) and
        fills :attr:`patches` and the wheelset states (:meth:`kinematics`).
        """
        out = np.zeros(self._ndof)
        s = self.s_guess.copy()
        self.lost = self._forces(self._thread_params, self.table, np.ascontiguousarray(q, dtype=float),
                                 np.ascontiguousarray(q_t, dtype=float), self.ref, s, out, self.patches, self._kin,
                                 self._order())
        return out

    def _order(self):
        """:func:`spread_order` for numba's present number of threads (which a program may change); a copy of
        the law's params for each of them (a thread's index indexes the copies: one too few would write
        past them)."""
        threads = numba.get_num_threads()
        if threads not in self._orders:
            if threads > self._thread_count:
                self._thread_count = threads
                self._thread_params = thread_params(self.params, threads)
            self._orders[threads] = spread_order(self.n, threads)
        return self._orders[threads]

    def coordinate_indices(self, mbs):
        """Indices of the object's coordinates in the system's ODE2 vector (after ``mbs.Assemble()``).

        :attr:`block` consecutive entries per wheelset: its node's 6 and, with
        track sections, its section's 3.
        """
        return np.concatenate([mbs.GetNodeODE2Index(n) + np.arange(6 if i % 2 == 0 or self.block == 6 else 3)
                               for i, n in enumerate(self.nodes)])

    def track_displacements(self, q):
        """Lateral, vertical (m) and roll (rad) displacement of each track section, (n, 3); zeros for a rigid track.

        ``q``: the object's coordinates (:meth:`state`).
        """
        if self.block == 6:
            return np.zeros((self.n, 3))
        return np.asarray(q, dtype=float).reshape(self.n, 9)[:, 6:]

    def record(self, mbs, indices):
        """Evaluate the converged current state of ``mbs`` (``indices`` from :meth:`coordinate_indices`).

        Returns :attr:`patches` (refreshed); call at output times only. A
        converged step ends with a residual evaluation at its final state, so
        the force function's last call usually holds these outputs already:
        they are taken from it when its coordinates and velocities equal the
        current ones bit for bit, evaluated afresh otherwise.
        """
        q, q_t = self.state(mbs, indices)
        last = self._last_state
        if last is not None and (q == last[0]).all() and (q_t == last[1]).all():
            self.patches[...] = self._scratch
            self._kin[...] = self._kin_scratch
        else:
            self.evaluate(q, q_t)
        return self.patches

    def kinematics(self):
        """Wheelset states in track axes at the last :meth:`evaluate` (or :meth:`record`).

        Returns
        -------
        dict of (n,) arrays
            :data:`KINEMATICS`: ``s`` track position (m), ``lateral``,
            ``vertical`` centre in the canted track frame (m), ``roll``,
            ``yaw`` (rad, read from ``R^T A = Rx(roll) Rz(yaw)`` as the
            contact law reads them), ``speed`` forward velocity (m/s) and
            ``spin`` angular velocity about the axle (rad/s).
        """
        return {name: self._kin[:, i].copy() for i, name in enumerate(KINEMATICS)}

    @property
    def kinematics_array(self):
        """The states of :meth:`kinematics` as one (n, len(KINEMATICS)) array (a view: read, do not keep)."""
        return self._kin

    def state(self, mbs, indices):
        """Node coordinates and velocities of the wheelsets in the current state of ``mbs``."""
        q = np.asarray(mbs.systemData.GetODE2Coordinates())[indices]
        q_t = np.asarray(mbs.systemData.GetODE2Coordinates_t())[indices]
        return q, q_t

    def track_positions(self):
        """Track arc length of each wheelset centre at the last evaluation, m."""
        return self.s_guess.copy()


def wheel_sums(patches):
    """Per-wheel totals over the patches: ``(Y, Q, N)`` arrays of shape (n, 2), N."""
    return (patches[..., FIELD["Y"]].sum(axis=-1), patches[..., FIELD["Q"]].sum(axis=-1),
            patches[..., FIELD["normal_force"]].sum(axis=-1))
