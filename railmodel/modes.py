"""Rigid-body eigenmodes of a train, labelled by dominant body and motion.

Linearisation (documented choice)
    The train is built with ``wheel_rail="springs"`` (wheelsets held on the
    track by vertical and lateral springs, free to roll longitudinally, see
    :mod:`railmodel.model.train`) on straight track, at rest in its static
    equilibrium (the preloaded nominal geometry). Exudyn's
    ``ComputeLinearizedSystem`` gives ``M`` and ``D``; the stiffness ``K`` is
    the central-difference tangent of Exudyn's ODE2 right-hand side
    (:func:`railmodel.model.runner.tangent_stiffness`): the analytic connector Jacobian that
    ``ComputeLinearizedSystem`` uses leaves out the geometric stiffness of
    preloaded elements (the buffers and chain of a screw coupling pass a yaw
    stiffness through their preload). The nonlinear elements enter with their
    tangents: dampers below blow-off, bump stops inside their clearance. The damped modes are the eigenvalues of the
    first-order form ``[[0, I], [-M^-1 K, -M^-1 D]]`` (scipy). The frequency is
    the undamped one, ``|lambda| / 2 pi``, the damping ratio
    ``-Re(lambda) / |lambda|``. Rigid modes (wheel spin, the train rolling
    along) fall below :data:`RIGID_MODE_HZ` and are left out.

Labels
    Each mode's kinetic energy ``0.5 v^T M v`` is split per body and per
    motion (x, y, z translation and roll, pitch, yaw, in the body's axes).
    The label comes from the body kind with the largest share and its largest
    motion (a coupled lateral carbody mode is "roll" when its roll centre lies
    above the centre of gravity, "sway" when below: the upper and lower sway
    modes of vehicle dynamics): carbody -> sway (y), roll, bounce (z), yaw, pitch, longitudinal
    (x); bogie -> bogie sway, roll, bounce, yaw, pitch (bogie x motion is
    longitudinal); wheelset -> wheelset. ``vehicle`` is ``locomotive`` or
    ``wagon`` (from the vehicle's name) of the vehicle with the largest share.
"""

from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg

from railmodel.model.bodies import BOGIE, CARBODY, WHEELSET
from railmodel.model.runner import linearize

#: modes below this frequency are rigid-body motions (wheel spin, rolling along), Hz
RIGID_MODE_HZ = 0.05

VOCABULARY = ("carbody sway", "carbody roll", "carbody bounce", "carbody yaw", "carbody pitch", "longitudinal",
              "bogie pitch", "bogie roll", "bogie bounce", "bogie yaw", "bogie sway", "wheelset")

_MOTION = ("x", "y", "z", "roll", "pitch", "yaw")
_LABELS = {
    CARBODY: {"x": "longitudinal", "y": "carbody sway", "z": "carbody bounce", "roll": "carbody roll",
              "pitch": "carbody pitch", "yaw": "carbody yaw"},
    BOGIE: {"x": "longitudinal", "y": "bogie sway", "z": "bogie bounce", "roll": "bogie roll",
            "pitch": "bogie pitch", "yaw": "bogie yaw"},
}


@dataclass(frozen=True)
class Mode:
    frequency_hz: float  # undamped natural frequency |lambda| / 2 pi
    damping_ratio: float  # -Re(lambda) / |lambda|
    label: str  # from VOCABULARY
    vehicle: str  # locomotive | wagon
    vehicle_index: int  # 0 = first vehicle
    energy_share: float  # share of the kinetic energy in the labelled body kind and motion

    def as_dict(self):
        return asdict(self)


def vehicle_role(vehicle):
    """``locomotive`` or ``wagon`` from the vehicle's name."""
    return "locomotive" if "locomotive" in vehicle.name.lower() else "wagon"


def _body_coordinates(train):
    """For each body: (vehicle index, kind, first ODE2 coordinate). Node coordinates are in node order."""
    # rigid nodes have 6 ODE2 coordinates each, numbered in creation order
    out = []
    for vehicle, kind, _, node in train.body_nodes():
        out.append((vehicle, kind, 6 * node))
    return out


def _sway_or_roll(v, bodies, train, vehicle, rotations):
    """Coupled lateral carbody mode: ``y`` (sway, roll centre below the centre of gravity) or ``roll``.

    A rotation ``w`` about a roll centre at height ``z_c`` moves the centre of
    gravity (height ``z_g``) laterally by ``v_y = -w (z_g - z_c)``, so the roll
    centre lies above the centre of gravity (the upper, roll mode) when
    ``Re(v_y conj(w)) > 0``.
    """
    vm = train.vehicles[vehicle]
    node = vm.carbody_node
    c0 = [c for (vi, kind, c), (_, _, _, n) in zip(bodies, train.body_nodes()) if n == node][0]
    rot = rotations[node]
    vy = (rot.T @ v[c0:c0 + 3])[1]
    wx = v[c0 + 3]
    return "roll" if (vy * np.conj(wx)).real > 0 else "y"


def eigenmodes(M, K, D):
    """Damped eigenvalues and velocity mode shapes of ``M q'' + D q' + K q = 0``.

    Returns
    -------
    lam : numpy.ndarray, complex, shape (m,)
        Eigenvalues with positive imaginary part (one per oscillating mode) and
        the real ones of overdamped modes, sorted by ``|lambda|``.
    shapes : numpy.ndarray, complex, shape (n, m)
        Displacement parts of the eigenvectors.
    """
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    lam, vec = scipy.linalg.eig(A)
    keep = lam.imag >= -1e-9
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(np.abs(lam))
    return lam[order], vec[:, order]


def train_modes(train_setup, max_frequency=12.0):
    """Labelled rigid-body modes of a train up to ``max_frequency`` (Hz), sorted by frequency."""
    M, K, D, train, _keep = linearize(train_setup)
    lam, shapes = eigenmodes(M, K, D)
    bodies = _body_coordinates(train)
    roles = [vehicle_role(v.layout.vehicle) for v in train.vehicles]
    rotations = {node: v.poses[key][1] for v in train.vehicles for key, node in v.nodes.items()}
    modes = []
    for lam_i, shape in zip(lam, shapes.T):
        f = abs(lam_i) / (2 * np.pi)
        if f < RIGID_MODE_HZ or f > max_frequency or abs(lam_i.imag) < 1e-9:
            continue  # rigid motions, out of range, overdamped (not oscillating)
        v = lam_i * shape  # velocity shape
        energy = {}
        for (vehicle, kind, c0), (_, _, _, node) in zip(bodies, train.body_nodes()):
            block = M[c0:c0 + 6, c0:c0 + 6]
            rot = rotations[node]
            vv = v[c0:c0 + 6]
            # per-motion kinetic energy with the diagonal of the body's mass block, in body axes
            vt = rot.T @ vv[:3]
            vr = vv[3:]
            e = np.concatenate([np.abs(vt) ** 2 * np.diag(block)[:3], np.abs(vr) ** 2 * np.diag(block)[3:]])
            energy[(vehicle, kind)] = energy.get((vehicle, kind), 0.0) + e
        total = sum(e.sum() for e in energy.values())
        by_kind = {}
        for (vehicle, kind), e in energy.items():
            by_kind[kind] = by_kind.get(kind, 0.0) + e
        kind = max(by_kind, key=lambda k: by_kind[k].sum())
        if kind == WHEELSET:
            label, share = "wheelset", by_kind[kind].sum() / total
        else:
            motion = _MOTION[int(np.argmax(by_kind[kind]))]
            vehicle = max((vi for vi, k in energy if k == kind), key=lambda vi: energy[(vi, kind)].sum())
            if kind == CARBODY and motion in ("y", "roll"):
                motion = _sway_or_roll(v, bodies, train, vehicle, rotations)
            label = _LABELS[kind][motion]
            share = (by_kind[kind][1] + by_kind[kind][3]) / total if motion in ("y", "roll") and kind == CARBODY \
                else by_kind[kind][_MOTION.index(motion)] / total
        vehicle = max((vi for vi, k in energy if k == kind), key=lambda vi: energy[(vi, kind)].sum())
        modes.append(Mode(float(f), float(-lam_i.real / abs(lam_i)), label, roles[vehicle], int(vehicle),
                          float(share)))
    return sorted(modes, key=lambda m: m.frequency_hz)
