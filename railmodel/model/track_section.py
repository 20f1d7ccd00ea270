"""Co-running track sections: the track under each wheelset that gives way, on springs and dampers to ground.

Each wheelset runs on its own section of track: both rails with the
sleepers and the ballast that move with them, taken as one rigid body that
travels with the wheelset (a *co-running* or moving track mass, the track
model SIMPACK, VAMPIRE and GENSYS use for curves and switches). Its three
coordinates are displacements in the canted track frame at the wheelset:

- ``y`` lateral (m, left), ``z`` vertical (m, up) of the centre-line point
  at rail-top level,
- ``phi`` roll (rad, about the track x axis through that point, positive
  lifting the left rail),

with a diagonal mass, stiffness and damping to ground (the track file's
``support``). In two layers (``two_layer_support``) the section is the
rails alone, on their pads and fastenings over a sleeper section that
carries the sleepers and ballast on the ballast's springs to ground, both
with the same three coordinates: the wheel then rings against the rail's
tens of kilograms on the pad's damping, as in service, and not against the
whole track's half tonne on the contact's damping alone
(docs/track_data.md). The wheel-rail contact object
(:class:`railmodel.model.contact_object.WheelRailContact`) evaluates the
contact relative to the section and applies the reaction to it. Sections
are independent of each other: wheelsets 2.5 m apart interact little
through a ballasted track (the rail's decay length is about 0.8 m), and a
section carries no longitudinal motion.

References
----------
.. [1] Knothe, K. and Grassie, S. L., Modelling of railway track and
   vehicle/track interaction at high frequencies, Vehicle System Dynamics
   22 (1993) 209-262 (moving-mass track models and their range, below about
   100 Hz for one mass).
.. [2] Chaar, N. and Berg, M., Simulation of vehicle-track interaction with
   flexible wheelsets, moving track models and field tests, Vehicle System
   Dynamics 44 sup1 (2006) 921-931.
"""

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from scipy.linalg import block_diag

#: coordinates of a track section, in order
SECTION_COORDINATES = ("lateral", "vertical", "roll")


@dataclass(frozen=True)
class TrackSections:
    """The track sections of a train: the nodes the wheels run on (one per wheelset, train order; with two
    layers the rails'), the sections' object and, with two layers, the sleeper layer's nodes."""

    nodes: list
    object_number: object
    support: object  # railmodel.config.schema.TrackSupport or TwoLayerSupport
    sleeper_nodes: tuple = ()

    def sleeper_indices(self, mbs):
        """Indices (n, 3) of the sleeper sections' lateral, vertical and roll displacements in the system's
        ODE2 vector (after ``mbs.Assemble()``); None with one layer."""
        if not self.sleeper_nodes:
            return None
        return np.array([mbs.GetNodeODE2Index(n) for n in self.sleeper_nodes])[:, None] + np.arange(3)


def section_matrices(support):
    """Diagonal mass, stiffness and damping matrices (3 x 3) of one section layer, SI units."""
    mass = np.diag([support.lateral_mass, support.vertical_mass, support.roll_inertia])
    stiffness = np.diag([support.lateral_stiffness, support.vertical_stiffness, support.roll_stiffness])
    damping = np.diag([support.lateral_damping, support.vertical_damping, support.roll_damping])
    return mass, stiffness, damping


def layers(support):
    """The layers of a support, top first: ``[support]`` or ``[rail, sleeper]``."""
    return [support.rail, support.sleeper] if hasattr(support, "rail") else [support]


def add_track_sections(mbs, axle_loads, support):
    """One track section per wheelset (one or two layers), each starting in its static deflection under its axle load.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    axle_loads : sequence of float
        Static vertical load on each section, N (train order).
    support : railmodel.config.schema.TrackSupport or TwoLayerSupport

    Returns
    -------
    TrackSections
    """
    loads = np.asarray(axle_loads, dtype=float)
    stack = layers(support)
    matrices = [section_matrices(layer) for layer in stack]
    # a layer's static deflection: its own springs' and those of the layers below it
    sag = [sum(1.0 / m[1][1, 1] for m in matrices[i:]) for i in range(len(stack))]
    nodes = [[mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * 3,
                                              initialCoordinates=[0.0, -load * sag[i], 0.0],
                                              initialCoordinates_t=[0.0] * 3, numberOfODE2Coordinates=3))
              for load in loads] for i in range(len(stack))]
    # each layer's springs and dampers act between it and the layer below (the ground under the last):
    # row j of chain is layer j's displacement relative to the next
    chain = np.eye(len(stack)) - np.eye(len(stack), k=1)
    section = [block_diag(*(m[0] for m in matrices)),
               *(sum(np.kron(np.outer(c, c), m[i]) for c, m in zip(chain, matrices)) for i in (1, 2))]

    def block_diagonal(block):
        m = exu.MatrixContainer()
        m.SetWithDenseMatrix(np.kron(np.eye(len(loads)), block), useDenseMatrix=False)
        return m

    # the springs are unloaded at zero displacement; the wheels' weight holds each section down
    obj = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[layer[k] for k in range(len(loads)) for layer in nodes],
                                              massMatrix=block_diagonal(section[0]),
                                              stiffnessMatrix=block_diagonal(section[1]),
                                              dampingMatrix=block_diagonal(section[2]),
                                              forceVector=np.zeros(3 * len(stack) * len(loads)),
                                              visualization=eii.VObjectGenericODE2(show=False)))
    return TrackSections(nodes[0], obj, support, tuple(nodes[1]) if len(stack) > 1 else ())
