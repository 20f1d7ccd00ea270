"""The per-patch output fields of the wheel-rail contact: one registry of name, unit and meaning.

Every contact law writes, per wheel and contact patch, the fields below in
this order, on the last axis of its ``patches`` array. The first
:data:`INTERFACE_FIELDS` are those every law must write (the contact-law
interface of :mod:`railmodel.model.contact_object`, which the runner
records); the rest are those of the shipped law
(:func:`railmodel.contact.wheelset.contact_law`). The Dataset of a run takes
its variables' units and long names from here.

Sign conventions: track axes x forward, y left, z up. ``Y`` is the lateral
force of the wheel on the rail in track axes, positive towards that wheel's
field side (left wheel +y, right wheel -y); ``Q`` its vertical force on the
rail, positive down (:mod:`railmodel.evaluation`).
"""

from typing import NamedTuple


class PatchField(NamedTuple):
    name: str
    unit: str
    meaning: str


#: the registry, in the order of the last axis of ``patches``
PATCH_FIELD_INFO = (
    PatchField("normal_force", "N", "normal contact force, along the contact normal, >= 0"),
    PatchField("creep_force_long", "N", "tangential force of the rail on the wheel, rolling direction (patch axes)"),
    PatchField("creep_force_lat", "N", "tangential force of the rail on the wheel, lateral in the contact plane"),
    PatchField("Y", "N", "lateral force of the wheel on the rail, track axes, + towards the field side"),
    PatchField("Q", "N", "vertical force of the wheel on the rail, track axes, + down"),
    PatchField("x_contact", "m", "contact point ahead of the wheelset centre, track axes"),
    PatchField("y_contact", "m", "contact point lateral position from the track centre, + left"),
    PatchField("y_wheel", "m", "contact point in the wheel profile's own lateral coordinate"),
    PatchField("contact_angle", "rad", "contact angle, + towards the flange"),
    PatchField("creepage_long", "1", "longitudinal creepage"),
    PatchField("creepage_lat", "1", "lateral creepage"),
    PatchField("spin", "1/m", "spin creepage"),
    PatchField("penetration", "m", "normal approach of wheel and rail, > 0 in contact"),
    PatchField("y_rail", "m", "contact point in the rail profile's own lateral coordinate"),
    PatchField("semi_axis_long", "m", "Hertz semi-axis a, rolling direction"),
    PatchField("semi_axis_lat", "m", "Hertz semi-axis b, lateral"),
    PatchField("max_pressure", "Pa", "Hertz maximum pressure p0"),
    PatchField("spin_moment", "N m", "moment of the rail on the wheel about the contact normal"),
)
#: the fields every contact law writes first (the contact-law interface)
INTERFACE_FIELDS = 13
#: names of all fields, and of the interface's
PATCH_FIELDS = tuple(f.name for f in PATCH_FIELD_INFO)
INTERFACE = PATCH_FIELDS[:INTERFACE_FIELDS]
#: unit and meaning by name
UNITS = {f.name: f.unit for f in PATCH_FIELD_INFO}
MEANINGS = {f.name: f.meaning for f in PATCH_FIELD_INFO}
