"""A dynamic model: one named ``casadi.Function`` f(x, u, p) -> (xdot, y) and its signal tables."""
import casadi as ca
import numpy as np

from .errors import GHVInputError
from .signals import SignalTable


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
    """

    def __init__(self, name, f, states, controls, params, outputs, default_params, info):
        self.name, self.f = name, f
        self.states = SignalTable("state", states)
        self.controls = SignalTable("control", controls)
        self.params = SignalTable("parameter", params)
        self.outputs = SignalTable("output", outputs)
        self.default_params = np.asarray(default_params, dtype=float).reshape(len(self.params))
        self.info = dict(info)
        self._jac = None
        sizes = (f.size1_in(0), f.size1_in(1), f.size1_in(2), f.size1_out(1))
        if sizes != (len(self.states), len(self.controls), len(self.params), len(self.outputs)):
            raise ValueError(f"{name}: function sizes {sizes} do not match the signal tables")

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

    def mapped(self, n, threads=1):
        """f mapped over ``n`` columns (x: nx-by-n, u: nu-by-n, p: np-by-n).

        ``threads`` > 1 evaluates in that many threads; for the fastest evaluation compile the model
        first (:func:`compiled`).
        """
        if n < 1:
            raise GHVInputError(f"n: must be >= 1, got {n}")
        if threads < 1:
            raise GHVInputError(f"threads: must be >= 1, got {threads}")
        return self.f.map(n, "thread", threads) if threads > 1 else self.f.map(n)


def compiled(model):
    """A copy of ``model`` whose ``f`` is compiled to native code (see :mod:`ghv_casadi.compiled`)."""
    from .compiled import compile_function
    m = Model(model.name, compile_function(model.f), model.states.signals, model.controls.signals,
              model.params.signals, model.outputs.signals, model.default_params, {**model.info, "compiled": True})
    return m
