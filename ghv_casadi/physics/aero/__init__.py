"""Generic aerodynamic building blocks: :mod:`.polynomial` (polynomial fits stored as data, evaluated
as CasADi expressions).  A vehicle's own database lives with the vehicle (the GHV's:
:mod:`ghv_casadi.vehicles.ghv.aero`)."""
