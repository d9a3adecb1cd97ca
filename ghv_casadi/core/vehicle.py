"""What a vehicle tells the generic analysis about itself.

A :class:`~ghv_casadi.core.model.Model` carries one :class:`Vehicle` (``model.vehicle``).  The
generic procedures (trim, linearization, modes, sweeps, performance, the command line) ask it,
instead of knowing any vehicle by name:

* its air data at an altitude (:meth:`Vehicle.air_data`: the density and speed of sound of the
  atmosphere the model was built with), hence the speed at a Mach number and the dynamic pressure;
* the state vector at a flight condition (:meth:`Vehicle.state_at`);
* its trim templates (:meth:`Vehicle.trim_template`, one per name in :attr:`Vehicle.trim_modes`);
* its default linearization sets (:attr:`Vehicle.linearization`);
* the validity ranges of the flight-condition inputs (:attr:`Vehicle.ranges`);
* optionally a dynamic-pressure corridor (:attr:`Vehicle.corridor_psf`) and an aerodynamic
  database to evaluate on its own (:meth:`Vehicle.aero_coefficients`).

The signal tables carry the rest (a signal's ``group`` and ``role``, see
:class:`~ghv_casadi.core.signals.Signal`).  A new vehicle is a function returning a ``Model`` with a
``Vehicle`` subclass; nothing in the generic modules changes (``ghv trim --vehicle
my_vehicle.py:build`` loads it).
"""
import casadi as ca
import numpy as np

from ..errors import GHVInputError
from .cache import cached_function

#: Validity ranges of the trim-mode inputs that are not the vehicle's own data (CLI units).
DEFAULT_RANGES = {
    "gamma_deg": (-30.0, 30.0),
    "bank_deg": (-80.0, 80.0),
    "turn_rate_deg_s": (-20.0, 20.0),
    "load_factor": (-3.0, 10.0),
}


class Vehicle:
    """Vehicle-specific knowledge of a model (subclass it; every method has a clear default).

    Attributes
    ----------
    name : str
        The vehicle's name, recorded in results.
    trim_modes : tuple of str
        The trim modes :meth:`trim_template` knows (e.g. ``('level', 'climb', 'turn', 'pullup')``).
    linearization : dict
        ``{'states': [...], 'inputs': [...], 'outputs': [...]}``: the default sets of
        :func:`~ghv_casadi.analysis.linearize.linearize` (None: all states or controls, no outputs).
    ranges : dict
        ``{'mach': (lo, hi), 'altitude_ft': (lo, hi), 'weight_lbf': (lo, hi), 'gamma_deg': ...}``:
        where the model's data hold, checked at the edges (CLI, files).  A missing key is unchecked.
    corridor_psf : tuple of float or None
        A dynamic-pressure corridor [lbf/ft^2] (reported by trims, drawn on plots), or None.
    default_weight_lbf : float or None
        The weight trims use unless told (None: the model has a fixed mass).
    atmosphere : object or None
        The atmosphere the model was built with (anything with ``symbolic(altitude_ft)`` returning
        ``density`` and ``speed_of_sound``, as :mod:`ghv_casadi.physics.atmosphere`'s models do): the
        default :meth:`air_data` evaluates it.
    actuators : tuple of Actuator
        The control-surface actuators a simulation puts in the loop
        (:class:`~ghv_casadi.physics.actuators.Actuator`; empty: the controls act directly).
    control_axes : dict
        ``{'pitch': {control: weight}, 'roll': {...}, 'yaw': {...}}``: how a flight controller's pitch,
        roll and yaw commands [rad] map onto the controls (e.g. symmetric and differential elevons).
    validity : dict
        ``{output name: (lower, upper)}``: the box a simulation stops on leaving (the aero data's
        alpha and Mach range, in the outputs' units).
    limits : dict
        ``{name: {'signal', 'lower', 'upper', 'unit', 'source'}}``: the vehicle's flight limits on
        outputs (library units; a bound may be None), which problem files use by name (phase key
        ``limits``) and the admissibility audit (:mod:`ghv_casadi.analysis.audit`) checks.
    control_margins : dict
        ``{control name: margin}``: how far inside its travel a plan keeps each surface (the
        control's unit), used by the ``control_margin`` limit of problem files and by the audit.
    admissibility : tuple
        The audit's rules of the model's physics (:class:`ghv_casadi.core.admissibility.Rule`): where the
        data hold and what the physics forbids (negative drag, an Isp above its bound, ...).
    """

    name = "vehicle"
    trim_modes = ()
    linearization = {"states": None, "inputs": None, "outputs": None}
    ranges = DEFAULT_RANGES
    corridor_psf = None
    default_weight_lbf = None
    atmosphere = None
    actuators = ()
    control_axes = {}
    validity = {}
    limits = {}
    control_margins = {}
    admissibility = ()
    _air_function = None

    def air_data(self, altitude_ft):
        """``(density [slug/ft^3], speed of sound [ft/s])`` at ``altitude_ft`` (numeric): the
        vehicle's :attr:`atmosphere`, as one CasADi Function built on first use."""
        if self.atmosphere is None:
            raise GHVInputError(f"vehicle {self.name!r} does not say its air data (Vehicle.atmosphere or air_data)")
        if self._air_function is None:
            def make():
                h = ca.SX.sym("altitude_ft")
                atm = self.atmosphere.symbolic(h)
                return ca.Function("air_data", [h], [atm["density"], atm["speed_of_sound"]])

            options = getattr(self.atmosphere, "options", None)
            # the Function is cached on disk by the atmosphere's options (building it takes ~10 ms, which
            # the CLI's start-up would feel; loading it ~1 ms)
            self._air_function = cached_function("air_data", options(), make) if options else make()
        rho, a = self._air_function(altitude_ft)
        return float(rho), float(a)

    def speed_of_sound(self, altitude_ft):
        """Speed of sound [ft/s] at ``altitude_ft``."""
        return float(self.air_data(altitude_ft)[1])

    def dynamic_pressure_psf(self, mach, altitude_ft):
        """Dynamic pressure 1/2 rho V^2 [lbf/ft^2] at ``mach`` and ``altitude_ft``."""
        rho, a = self.air_data(altitude_ft)
        return 0.5 * float(rho) * (mach * float(a)) ** 2

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        """The state vector of ``model`` flying at ``mach`` and ``altitude_ft`` with the given wind
        angles [rad], wings level, on a level path (as far as the states can say so)."""
        raise GHVInputError(f"vehicle {self.name!r} does not build states from a flight condition")

    def trim_template(self, model, mode, speed_ft_s, mach, altitude_ft, weight_lbf=None, gamma_rad=0.0,
                      bank_rad=None, turn_rate_rad_s=None, load_factor=None, heading_rad=np.pi / 2,
                      latitude_rad=0.0):
        """The fields of a :class:`~ghv_casadi.analysis.trim.TrimSpec` for ``mode`` (a dict with
        ``fixed``, ``bounds``, ``derivatives``, ``outputs``, ``guess``, ``links``, ``condition`` and
        optionally ``bound_notes``); ``speed_ft_s`` is the speed of ``mach`` at ``altitude_ft``."""
        raise GHVInputError(f"vehicle {self.name!r} has no trim templates; write a TrimSpec")

    def aero_coefficients(self, mach, alpha_rad, beta_rad, surfaces):
        """The aerodynamic coefficients ``{name: value}`` at a condition; ``surfaces``: ``{control
        name: deflection [rad]}`` of the model's surface controls."""
        raise GHVInputError(f"vehicle {self.name!r} has no aerodynamic database to evaluate on its own")

    def aero_description(self):
        """``(title, options dict)`` of the aerodynamic database (for reports)."""
        return f"{self.name} aerodynamic coefficients", {}


class GenericVehicle(Vehicle):
    """What a model without a vehicle of its own reports: nothing beyond its signal tables."""

    name = "model"
