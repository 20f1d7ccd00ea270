"""Rigid bodies of the two-bogie vehicle template and their placement on the track.

Vehicle axes: ``x`` forward, ``y`` left, ``z`` up, origin on the track
centre-line at top of rail, midway between the bogie pivots. The template
(``two_bogie_vehicle``) has 7 bodies: the carbody, 2 bogie frames (0 front,
1 rear) and 4 wheelsets (axle 0-3, front to rear; axles 0, 1 in bogie 0).
Every body is an Exudyn rigid body with a rotation-vector Lie-group node
(``NodeType.RotationRotationVector``, 6 DOF; why: docs/performance.md, the probe measurements), so the
vehicle has 42 DOF.

On the track, a point at vehicle abscissa ``x`` belongs to the track station
``s = s_centre + x``. A wheelset sits on the centre-line at its station,
in the track frame there (heading and cant). A bogie frame and the carbody
are straight bodies on the chord between the stations of their supports
(the wheelsets of the bogie; the bogie pivots): position midway on the chord,
heading of the chord, mean cant. Inside a curve the suspension therefore starts
with the small deflections a real vehicle has there (a few mm at R = 260 m).
"""

from dataclasses import dataclass
from math import cos, sin, sqrt

import numpy as np
import exudyn as exu
from numba import njit
from exudyn.rigidBodyUtilities import RigidBodyInertia

#: body kinds of the template, in the order of :attr:`VehicleLayout.bodies`
CARBODY, BOGIE, WHEELSET = "carbody", "bogie", "wheelset"


@dataclass(frozen=True)
class BodyLayout:
    """One body of the template in the straight nominal vehicle."""

    kind: str  # carbody | bogie | wheelset
    index: int  # bogie 0/1 or axle 0-3 (0 for the carbody)
    x: float  # m, abscissa of the centre of gravity in vehicle axes
    z: float  # m, height of the centre of gravity above top of rail
    span: float  # m, half distance between the supports that set its heading (0: own station)
    data: object  # schema.RigidBody / schema.Wheelset

    @property
    def position(self):
        """Centre of gravity in vehicle axes, m."""
        return np.array([self.x, 0.0, self.z])


@dataclass(frozen=True)
class VehicleLayout:
    """The 7 bodies of a two-bogie vehicle: carbody, bogies 0-1, wheelsets 0-3."""

    vehicle: object  # schema.Vehicle
    bodies: tuple  # BodyLayout: carbody, bogie 0, bogie 1, wheelset 0..3

    @classmethod
    def of(cls, vehicle):
        g = vehicle.geometry
        A, a = g.bogie_pivot_half_distance, g.half_wheelbase
        r0 = vehicle.wheelset.nominal_wheel_radius
        bodies = [BodyLayout(CARBODY, 0, 0.0, vehicle.carbody.cg_height, A, vehicle.carbody)]
        bogie_x = (A, -A)
        for b, xb in enumerate(bogie_x):
            bodies.append(BodyLayout(BOGIE, b, xb, vehicle.bogie_frame.cg_height, a, vehicle.bogie_frame))
        for j in range(4):
            xb = bogie_x[j // 2]
            bodies.append(BodyLayout(WHEELSET, j, xb + (a if j % 2 == 0 else -a), r0, 0.0, vehicle.wheelset))
        return cls(vehicle, tuple(bodies))

    @property
    def carbody(self):
        return self.bodies[0]

    def bogie(self, b):
        return self.bodies[1 + b]

    def wheelset(self, j):
        return self.bodies[3 + j]


def _rotation(heading, cant):
    """``Rz(heading) @ Rx(cant)``: the track-frame convention of railmodel.track."""
    ch, sh, cc, sc = np.cos(heading), np.sin(heading), np.cos(cant), np.sin(cant)
    return np.array([[ch, -sh * cc, sh * sc], [sh, ch * cc, -ch * sc], [0.0, sc, cc]])


def place_on_track(track, s, span, height):
    """Reference position and rotation of a body on the track.

    Parameters
    ----------
    track : object
        Alignment-like: ``frame(s) -> (origin, rotation)`` and ``cant(s)``.
    s : float
        Station of the body's centre, m.
    span : float
        Half distance between the stations of the supports that set the body's
        heading (0: the track frame at ``s``), m.
    height : float
        Height of the centre of gravity above the (canted) track plane, m.

    Returns
    -------
    position : numpy.ndarray, shape (3,)
        Global position, m.
    rotation : numpy.ndarray, shape (3, 3)
        Body axes in global coordinates.
    """
    if span == 0.0:
        origin, rot = track.frame(s)
        origin, rot = np.asarray(origin, float), np.asarray(rot, float)
    else:
        (o_front, _), (o_rear, _) = track.frame(s + span), track.frame(s - span)
        chord = np.asarray(o_front, float) - np.asarray(o_rear, float)
        heading = np.arctan2(chord[1], chord[0])
        cant = 0.5 * (float(track.cant(s + span)) + float(track.cant(s - span)))
        rot = _rotation(heading, cant)
        origin = 0.5 * (np.asarray(o_front, float) + np.asarray(o_rear, float))
    return origin + rot @ np.array([0.0, 0.0, height]), rot


def nearest_rotation_vector(rotvec, reference):
    """The rotation vector of the same rotation (angle + 2 pi n about its axis, n = -1, 0, 1) nearest ``reference``.

    Exudyn's rotation-vector coordinates are the increment from a node's
    reference: a rotation is written with the equivalent vector nearest it.
    """
    rotvec = np.asarray(rotvec, float)
    angle = np.linalg.norm(rotvec)
    if angle == 0.0:
        return rotvec
    return min((rotvec * (1.0 + 2.0 * np.pi * n / angle) for n in (-1, 0, 1)),
               key=lambda r: np.linalg.norm(r - reference))


def add_rigid_body(mbs, name, data, position, rotation, velocity, angular_velocity, gravity):
    """Create one rigid body with a rotation-vector Lie-group node.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    name : str
    data : schema.RigidBody
        Mass (kg) and principal moments of inertia about the centre of gravity
        in body axes (kg m^2, x roll, y pitch, z yaw).
    position, rotation : array_like
        Reference position (m) and rotation matrix (body axes in global).
    velocity, angular_velocity : array_like, shape (3,)
        Initial global velocity (m/s) and angular velocity (rad/s).
    gravity : array_like, shape (3,)
        Gravitational acceleration, m/s^2.

    Returns
    -------
    body, node : int
        Exudyn object and node numbers.
    """
    inertia = RigidBodyInertia(mass=data.mass, inertiaTensor=np.diag(data.inertia))
    item = mbs.CreateRigidBody(
        name=name, referencePosition=list(position), referenceRotationMatrix=np.asarray(rotation),
        initialVelocity=list(velocity), initialAngularVelocity=list(angular_velocity),
        inertia=inertia, gravity=list(gravity), nodeType=exu.NodeType.RotationRotationVector,
        returnDict=True, show=False)
    return int(item["bodyNumber"]), int(item["nodeNumber"])


@njit(cache=True)
def rotation_vector_matrix(nx, ny, nz, A):
    """Fill ``A`` with the rotation matrix of the rotation vector ``(nx, ny, nz)`` (Rodrigues)."""
    th2 = nx * nx + ny * ny + nz * nz
    if th2 < 1e-16:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        th = sqrt(th2)
        a = sin(th) / th
        b = (1.0 - cos(th)) / th2
    A[0, 0] = 1.0 - b * (ny * ny + nz * nz)
    A[1, 1] = 1.0 - b * (nx * nx + nz * nz)
    A[2, 2] = 1.0 - b * (nx * nx + ny * ny)
    A[0, 1] = -a * nz + b * nx * ny
    A[1, 0] = a * nz + b * nx * ny
    A[0, 2] = a * ny + b * nx * nz
    A[2, 0] = -a * ny + b * nx * nz
    A[1, 2] = -a * nx + b * ny * nz
    A[2, 1] = a * nx + b * ny * nz


@njit(cache=True)
def rotation_matrices(rotation_vectors):
    """Rotation matrices (n, 3, 3) of rotation vectors (n, 3) (Rodrigues)."""
    out = np.empty((rotation_vectors.shape[0], 3, 3))
    for i in range(rotation_vectors.shape[0]):
        rotation_vector_matrix(rotation_vectors[i, 0], rotation_vectors[i, 1], rotation_vectors[i, 2], out[i])
    return out


class NodeStates:
    """Poses and velocities of rigid-body nodes from one read of the system state.

    For output sampling: one ``GetODE2Coordinates`` (and ``_t``) call for all
    nodes instead of several ``GetNodeOutput`` calls per node. Create after
    ``mbs.Assemble()``; nodes are rotation-vector Lie-group nodes (6
    coordinates: position, rotation vector; velocities: global translational,
    angular in body axes).
    """

    def __init__(self, mbs, nodes):
        self.mbs = mbs
        self.rows = np.array([mbs.GetNodeODE2Index(int(n)) for n in nodes])[:, None] + np.arange(6)
        self.reference = np.array([mbs.GetNodeParameter(int(n), "referenceCoordinates") for n in nodes], float)

    def coordinates(self):
        """Node coordinates (reference included) and their velocities, (n, 6) each, of the current state."""
        sd = self.mbs.systemData
        return self.reference + sd.GetODE2Coordinates()[self.rows], sd.GetODE2Coordinates_t()[self.rows]

    def read(self):
        """``(position, rotation, velocity, angular_velocity_body)``: (n, 3), (n, 3, 3), (n, 3), (n, 3)."""
        return poses(*self.coordinates())


def poses(coordinates, velocities):
    """``(position, rotation, velocity, angular_velocity_body)`` from rotation-vector node coordinates.

    ``coordinates`` (reference included) and ``velocities`` (..., 6) as
    :meth:`NodeStates.coordinates` gives them, any leading dimensions (e.g.
    time samples x nodes); rotation matrices (..., 3, 3).
    """
    rv = np.ascontiguousarray(coordinates[..., 3:]).reshape(-1, 3)
    rotation = rotation_matrices(rv).reshape(coordinates.shape[:-1] + (3, 3))
    return coordinates[..., :3], rotation, velocities[..., :3], velocities[..., 3:]
