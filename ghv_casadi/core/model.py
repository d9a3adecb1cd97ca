"""A dynamic model: one named ``casadi.Function`` f(x, u, p) -> (xdot, y) and its signal tables."""
import casadi as ca
import numpy as np

from .signals import SignalTable
from .vehicle import GenericVehicle


class Model:
    """A vehicle model ready for simulation, trim, linearization and collocation.

    Attributes
    ----------
    name : str
    f : casadi.Function
        ``f(x, u, p) -> (xdot, y)``; inputs and outputs named ``x, u, p`` and ``xdot, y``.
    states, controls, params, outputs : SignalTable
        Names, units, scales, bounds and descriptions of x, u, p and y (``xdot`` has the units of
        x per second).
    default_params : numpy.ndarray
    info : dict
        The modelling options in force (aero, propulsion, atmosphere, Earth...), recorded in results.
    vehicle : Vehicle
        What the generic analysis asks of the vehicle (air data, states at a flight condition, trim
        templates, linearization sets, validity ranges); see :mod:`ghv_casadi.core.vehicle`.
    """

    def __init__(self, name, f, states, controls, params, outputs, default_params, info, vehicle=None):
        self.name, self.f = name, f
        self.states = SignalTable("state", states)
        self.controls = SignalTable("control", controls)
        self.params = SignalTable("parameter", params)
        self.outputs = SignalTable("output", outputs)
        self.default_params = np.asarray(default_params, dtype=float).reshape(len(self.params))
        self.info = dict(info)
        self.vehicle = vehicle if vehicle is not None else GenericVehicle()
        self._jac = None
        self._cache = {}      # derived objects kept as long as the model: see cached()
        sizes = (f.size1_in(0), f.size1_in(1), f.size1_in(2), f.size1_out(1))
        if sizes != (len(self.states), len(self.controls), len(self.params), len(self.outputs)):
            raise ValueError(f"{name}: function sizes {sizes} do not match the signal tables")

    def cached(self, key, factory):
        """The object derived from the model under ``key`` (trim NLPs, linearization graphs, the RK4
        step, the flight coordinates), built by ``factory()`` on first use and kept as long as the
        model: the one place the model's cache is written."""
        if key not in self._cache:
            self._cache[key] = factory()
        return self._cache[key]

    def __repr__(self):
        return (f"Model({self.name!r}: {len(self.states)} states, {len(self.controls)} controls, "
                f"{len(self.params)} parameters, {len(self.outputs)} outputs)")

    def _args(self, x, u, p):
        xv = self.states.vector(x, argname="x")
        uv = self.controls.vector(u, argname="u")
        pv = self.default_params if p is None else self.params.vector(p, default=self.default_params, argname="p")
        return xv, uv, pv

    def __call__(self, x, u, p=None):
        """Numeric (xdot, y) as numpy vectors; x, u, p as arrays or ``{name: value}`` mappings."""
        xdot, y = self.f(*self._args(x, u, p))
        return np.asarray(xdot).ravel(), np.asarray(y).ravel()

    def evaluate(self, x, u, p=None):
        """``{'xdot': {name: value}, 'y': {name: value}}`` at one point."""
        xdot, y = self(x, u, p)
        return {"xdot": self.states.as_dict(xdot), "y": self.outputs.as_dict(y)}

    def state(self, values=None, base=None):
        """A state vector from ``{name: value}``, the rest from ``base`` (or zero)."""
        return self.states.vector(values or {}, default=np.zeros(len(self.states)) if base is None else base)

    def control(self, values=None, base=None):
        """A control vector from ``{name: value}``, the rest from ``base`` (or zero)."""
        return self.controls.vector(values or {}, default=np.zeros(len(self.controls)) if base is None else base)

    @property
    def jacobians(self):
        """``casadi.Function`` (x, u, p) -> (A, B, C, D): exact Jacobians of xdot and y by AD."""
        if self._jac is None:
            x = ca.SX.sym("x", len(self.states))
            u = ca.SX.sym("u", len(self.controls))
            p = ca.SX.sym("p", len(self.params))
            xdot, y = self.f(x, u, p)
            self._jac = ca.Function(self.name + "_jac", [x, u, p],
                                    [ca.jacobian(xdot, x), ca.jacobian(xdot, u), ca.jacobian(y, x), ca.jacobian(y, u)],
                                    ["x", "u", "p"], ["A", "B", "C", "D"])
        return self._jac

    def speed_of_sound(self, altitude_ft):
        """Speed of sound [ft/s] of the model's atmosphere at ``altitude_ft``."""
        return self.vehicle.speed_of_sound(altitude_ft)

    def state_at(self, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        """The state vector at a flight condition (see :meth:`Vehicle.state_at`)."""
        return self.vehicle.state_at(self, mach, altitude_ft, alpha_rad, beta_rad, weight_lbf)


def compiled(model):
    """A copy of ``model`` whose ``f`` is compiled to native code (see :mod:`ghv_casadi.core.cache`)."""
    from .cache import compile_function
    return Model(model.name, compile_function(model.f), model.states.signals, model.controls.signals,
                 model.params.signals, model.outputs.signals, model.default_params, {**model.info, "compiled": True},
                 model.vehicle)
