"""The NASA winged-cone Generic Hypersonic Vehicle: everything that is the GHV's own.

- :mod:`.model`: the vehicle composed into a :class:`~ghv_casadi.core.model.Model` (6-DOF flat or
  spherical, 3-DOF point mass), its :class:`~ghv_casadi.core.vehicle.Vehicle` (ranges, trim modes,
  limits, admissibility rules) and :func:`build`;
- aerodynamics: :mod:`.aero` (the Keshmiri et al. three-regime polynomial database, AIAA 2005-6257,
  with its options), :mod:`.aero_tables` (tabulated at the NASA TM-102610 breakpoints),
  :mod:`.canard` and :mod:`.elevons` (the NASA TM-102610 increments), :mod:`.aero_database` (tables
  in, merging) and :mod:`.aero_fitting` (least squares into a coefficient file);
- engines: :mod:`.propulsion` (the named engine models and their options), :mod:`.propulsion_base`
  (what they share, the first-law Isp bounds), :mod:`.combined_cycle` (turbojet, ramjet, rocket,
  Keshmiri et al.), :mod:`.engine_deck` (the NASA TM-102610 hydrogen deck), :mod:`.rocket` (LOX/LH2);
- :mod:`.mass`: the mass properties against the weight.

The generic physics (atmosphere, Earth, frames, equations of motion, heating, actuators, polynomial
fits as data) stays in :mod:`ghv_casadi.physics`.
"""
from .model import ADMISSIBILITY, GHVComponents, GHVVehicle, build  # noqa: F401 (the package's interface)
