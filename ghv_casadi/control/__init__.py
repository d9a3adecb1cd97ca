"""Flight controllers, each a symbolic law ``u = k(t, x, y, c, u_ff)`` integrated with the vehicle.

* :class:`~.pid.PitchPID`: pitch-attitude (theta) or angle-of-attack hold, PID with back-calculation
  anti-windup and the surfaces' limits;
* :class:`~.ndi.PitchNDI`: the pitch axis by feedback linearization (dynamic inversion) through the
  model's own graph, the control effectiveness dq_dot/d(delta) by AD (as Wang, Liu & Li, APISAT 2014);
* :class:`~.lqr.LQR` and :func:`~.lqr.design_lqr`: full-state feedback on the exact linear model at
  a trim; :class:`~.schedule.GainSchedule`: LQR gains over a Mach grid, interpolated in the graph;
* :class:`~.lateral.LateralSAS`: yaw damper and roll-attitude hold.

Guidance along an optimal plan: :mod:`.tracking` (the TV-LQR path tracker the 6-DOF flights use) and
:mod:`.receding_horizon` (NMPC on fatrop over the plan's point mass, measured against the TV-LQR;
imported from there, not here).

The controllers are generic: they read the vehicle's ``control_axes`` (how pitch, roll and yaw
commands map onto its surfaces) and find the sign of each axis' effectiveness from the model at the
initial condition.  See :mod:`ghv_casadi.analysis.closed_loop` for how they enter the simulation.

:data:`CONTROLLERS` is the registry scenario files read (``type = "<kind>"``): every
:class:`Controller` subclass that declares a ``kind`` and its ``parameters`` joins it when it is
defined, here or in the user's own module; importing this package registers the built-in ones.
"""
from ..analysis.closed_loop import CONTROLLERS, Controller, Parameter
from .lateral import LateralSAS
from .lqr import LQR, design_lqr
from .ndi import PitchNDI
from .pid import PitchPID
from .schedule import GainSchedule, lqr_schedule

__all__ = ["CONTROLLERS", "Controller", "Parameter", "PitchPID", "PitchNDI", "LQR", "design_lqr", "GainSchedule",
           "lqr_schedule", "LateralSAS"]
