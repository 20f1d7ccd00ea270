"""Wheel-rail contact kernels: Hertz normal contact, Kalker coefficients, FASTSIM.

Plain numpy/numba functions without Exudyn. The ``*_nb`` functions are
``numba.njit(cache=True)`` kernels that other compiled kernels can call; the
others are their array interfaces. Conventions (axes, signs, units) are in
the docstrings of :mod:`.hertz` and :mod:`.fastsim`.
"""

from railmodel.contact.fastsim import (
    fastsim,
    fastsim_linear,
    fastsim_nb,
    fastsim_numpy,
    fastsim_patch_nb,
)
from railmodel.contact.hertz import (
    complete_elliptic_integrals_nb,
    contact_modulus,
    hertz_constants,
    hertz_constants_nb,
    hertz_ellipse,
    hertz_ellipse_from_load,
    hertz_normal_force,
    hertz_normal_force_nb,
    hertz_shape_nb,
)
from railmodel.contact.kalker import kalker_coefficients, kalker_coefficients_nb, kalker_rows_nb

__all__ = [
    "complete_elliptic_integrals_nb",
    "contact_modulus",
    "fastsim",
    "fastsim_linear",
    "fastsim_nb",
    "fastsim_numpy",
    "fastsim_patch_nb",
    "hertz_constants",
    "hertz_constants_nb",
    "hertz_ellipse",
    "hertz_ellipse_from_load",
    "hertz_normal_force",
    "hertz_normal_force_nb",
    "hertz_shape_nb",
    "kalker_coefficients",
    "kalker_coefficients_nb",
    "kalker_rows_nb",
]

# contact geometry, tables and the wheelset contact law (docs/contact_geometry.md)
from railmodel.contact.geometry import (  # noqa: E402
    WheelRailPair, flangeway_clearance, place_pair, rigid_contact, wheelset_contact,
)
from railmodel.contact.tables import (  # noqa: E402
    ContactTable, build_contact_table, equivalent_conicity, equivalent_conicity_kinematic,
    interpolate_table, rolling_radius_difference, turnout_contact_table,
)
from railmodel.contact.wheelset import (  # noqa: E402
    N_PATCH_FIELDS, PATCH_FIELDS, ContactMaterial, contact_law, evaluate_wheelset, law_params,
    train_contact_nb,
)

__all__ += [
    "WheelRailPair", "flangeway_clearance", "place_pair", "rigid_contact", "wheelset_contact",
    "ContactTable", "build_contact_table", "equivalent_conicity", "equivalent_conicity_kinematic",
    "interpolate_table", "rolling_radius_difference", "turnout_contact_table",
    "N_PATCH_FIELDS", "PATCH_FIELDS", "ContactMaterial", "contact_law", "evaluate_wheelset",
    "law_params", "train_contact_nb",
]
