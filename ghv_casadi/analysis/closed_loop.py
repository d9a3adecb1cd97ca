"""The vehicle, its actuators and its flight controllers as one CasADi graph.

The simulation state is ``z = [x, d, c]``: the model's states ``x``, the actuator positions ``d``
(one per actuated control, see :mod:`ghv_casadi.physics.actuators`) and the controllers' states
``c`` (integrators, filters).  With the model ``f(x, u, p) -> (xdot, y)``::

    u_ff  = u_base + sum of the input signals(t)         feed-forward (trim + test inputs)
    u_pre = u_ff with the actuated channels at d           what the surfaces do now
    y_pre = f(x, u_pre, p).y                               what the controllers measure
    u_cmd = u_ff, overwritten by each controller's commands k(t, x, y_pre, c, u_ff)
    u     = u_cmd with the actuated channels at d           applied to the vehicle
    z_dot = [f(x, u, p).xdot, actuator(d, u_cmd), controller state derivatives]

Measuring at the actuator positions (not the commands) keeps the loop free of algebraic loops.  A
channel a controller commands without an actuator acts at once.

Stop events are margins ``>= 0`` while the run may go on: the model's altitude above 0, the
vehicle's validity box (``Vehicle.validity``: the aero data's alpha and Mach range) and any limits
given on outputs (e.g. dynamic pressure, load factor), and the weight state's lower bound (the empty
weight: no engine burns past it).
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.registry import register
from ..core.signals import Signal, edge_name
from ..errors import GHVInputError
from ..units import DEG


@dataclass(frozen=True)
class Limit:
    """A stop event: output (or state, or a controller's reported signal) ``name`` must stay within
    [lower, upper] (internal units).  ``why = 'end'``: crossing it ends the run as completed (e.g. a
    guidance that has reached the plan's end)."""

    name: str
    lower: float
    upper: float
    why: str = "limit"


@dataclass(frozen=True)
class Parameter:
    """One parameter of a controller as a scenario file gives it (``[[controller]]`` keys).

    Attributes
    ----------
    name : str
        The file's key.
    kind : {'quantity', 'numbers', 'names', 'choice'}
        A number with a unit (``{ value, unit }``; a bare number where ``unit`` is ``'-'``), a
        non-empty list of numbers (weights), a non-empty list of names (states, controls, axes), or
        one of ``choices``.
    unit : str
        The library unit of a quantity (the file may give any unit convertible to it); for the
        other kinds, the unit of each element, for the documentation.
    required : bool
        The file must give it.
    argument : str or None
        The constructor's argument it fills (default: ``name``).
    choices : tuple of str
        The valid values of a ``'choice'``.
    default : object
        The value when the file does not give it, for the documentation (the constructor's default).
    description : str
    """

    name: str
    kind: str = "quantity"
    unit: str = "-"
    required: bool = False
    argument: str | None = None
    choices: tuple = ()
    default: object = None
    description: str = ""

    def __post_init__(self):
        if self.kind not in PARAMETER_KINDS:
            raise ValueError(f"parameter {self.name}: kind {self.kind!r} is not one of {PARAMETER_KINDS}")


PARAMETER_KINDS = ("quantity", "numbers", "names", "choice")

#: the controllers a scenario file can name, by ``kind``; filled as each Controller subclass that
#: declares a ``kind`` is defined
CONTROLLERS = {}


class Controller:
    """A flight controller: ``u = k(t, x, y, c, u_ff)`` with controller states ``c``.

    Subclasses set ``states`` (Signals of the controller states), ``outputs`` (Signals it reports,
    e.g. its command) and implement :meth:`build`; :meth:`prepare` is called once with the initial
    condition before the graph is built (e.g. to find the sign of the control effectiveness).

    A subclass that sets ``kind`` (the ``type`` a scenario file gives) and ``parameters`` (a tuple
    of :class:`Parameter`) is registered in :data:`CONTROLLERS` when it is defined: the scenario
    reader and the documentation loop over the registry, so a new controller needs no edit
    elsewhere.  :meth:`from_parameters` builds it from the file's values (override it when the
    controller is designed from the model, as the LQR is).
    """

    name = "controller"
    kind = None
    parameters = ()
    states = ()
    outputs = ()
    additive = False     # True: the commands are increments added to the other controllers' commands

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        kind = cls.__dict__.get("kind")
        if kind:
            names = [p.name for p in cls.parameters]
            if len(set(names)) != len(names):
                raise ValueError(f"controller {kind!r}: duplicate parameter names")
            register(CONTROLLERS, kind, cls, "controller kind")

    @classmethod
    def from_parameters(cls, model, x0, u0, p, **values):
        """The controller from a file's values (``{argument: value}`` in library units), at the
        scenario's initial state ``x0``, controls ``u0`` and parameters ``p``."""
        return cls(**values)

    def prepare(self, model, x0, u0, p):
        """Called once before :meth:`build` with the initial state, feed-forward controls and parameters."""

    def initial_state(self, model, x0, u0, p):
        """The controller states at t = 0 (default zeros)."""
        return np.zeros(len(self.states))

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        """Symbolic law: returns ``(commands {control: expr}, c_dot [expr], reported {output: expr})``.

        ``u_ff``: the feed-forward controls; ``u_now``: the controls as applied now (the actuated
        surfaces at their positions); ``y``: the model outputs at ``(x, u_now)``."""
        raise NotImplementedError

    def describe(self):
        return {"controller": self.name}


def axis_map(model, axis):
    """``{control: weight}`` of control axis ``axis`` ('pitch', 'roll', 'yaw') of the model's vehicle
    (``Vehicle.control_axes``); a clear error if it has none."""
    axes = model.vehicle.control_axes
    if axis not in axes:
        raise GHVInputError(f"{model.name}: the vehicle defines no {axis!r} control axis "
                            f"(Vehicle.control_axes has {', '.join(axes) or 'none'})")
    return axes[axis]


def signal_value(model, x, y, name):
    """A state or output of the model by name, from the symbols ``x`` and ``y``."""
    if name in model.states:
        return x[model.states.index(name)]
    if name in model.outputs:
        return y[model.outputs.index(name)]
    raise GHVInputError(f"{model.name}: no state or output named {name!r}")


def signal_rate(model, x, y, xdot, name):
    """The rate of a state or output along ``xdot``: its gradient in ``x`` (AD through ``y``'s graph)
    times ``xdot`` (e.g. alpha's rate, the path's turn rate in it, from the model's own dynamics)."""
    return ca.mtimes(ca.jacobian(signal_value(model, x, y, name), x), xdot)


class ClosedLoop:
    """A model with input signals, actuators and controllers, as Functions of (t, z, p).

    Parameters
    ----------
    model : Model
    base_controls : array (nu,)
        The controls before the input signals (e.g. a trim's), internal units.
    inputs : dict, optional
        ``{control: InputSignal}``, added to ``base_controls``.
    controllers : sequence of Controller
        Each commands its own controls (two controllers may not command the same control).
    actuators : sequence of Actuator, optional
        Default: the vehicle's (``model.vehicle.actuators``); ``()`` for none.
    limits : sequence of Limit
        Extra stop events.
    validity : bool
        Stop on leaving the vehicle's validity box.

    Attributes
    ----------
    F : casadi.Function
        ``(t, z, p) -> z_dot``, ``p`` = :meth:`loop_params` (the model's parameters, then the base
        controls: an input, not a constant, so one graph serves every trim and, compiled, one build
        every flight of the same structure).
    G : casadi.Function
        ``(t, z, p) -> (y, u, u_cmd, reported, margins)``.
    z_names : list of str
        The states, ``<control>_position`` for each actuator, then the controller states.
    """

    def __init__(self, model, base_controls, inputs=None, controllers=(), actuators=None, limits=(),
                 validity=True):
        self.model = model
        self.inputs = dict(inputs or {})
        self.controllers = tuple(controllers)
        acts = model.vehicle.actuators if actuators is None else actuators
        self.actuators = tuple(a for a in acts if a.control in model.controls)
        for name in self.inputs:
            model.controls.index(name)
        self.base = model.controls.vector(base_controls, argname="base_controls")
        self.limits = list(limits)
        if validity:
            for name, (lo, hi) in model.vehicle.validity.items():
                if name in model.outputs or name in model.states:
                    self.limits.append(Limit(name, lo, hi, "validity"))
        if "altitude" in model.states:
            self.limits.append(Limit("altitude", 0.0, np.inf, "ground"))
        if "weight" in model.states and np.isfinite(model.states["weight"].lower) and model.states["weight"].lower > 0:
            # no propellant left: an engine cannot burn past the empty weight
            self.limits.append(Limit("weight", model.states["weight"].lower, np.inf, "empty"))
        reported = {r.name for r in self.reported}
        for lim in self.limits:
            if lim.name not in model.outputs and lim.name not in model.states and lim.name not in reported:
                raise GHVInputError(f"limits: {model.name} has no state or output {lim.name!r}")
        self.z_names = (list(model.states.names) + [f"{a.control}_position" for a in self.actuators]
                        + [s.name for c in self.controllers for s in c.states])

    @property
    def reported(self):
        """The Signals the controllers report (their commands, increments), with their units."""
        return [s for c in self.controllers for s in c.outputs]

    def loop_params(self, p, base=None):
        """The ``p`` of :attr:`F` and :attr:`G`: the model's parameters ``p``, then the base controls
        (default the construction's)."""
        return np.concatenate([np.asarray(p, float).ravel(), self.base if base is None else np.asarray(base, float)])

    def u_ff_at(self, t):
        """Numeric feed-forward controls at time ``t`` [s]."""
        u = self.base.copy()
        for name, sig in self.inputs.items():
            u[self.model.controls.index(name)] += float(sig(t)[0])
        return u

    def breakpoints(self):
        return sorted({b for s in self.inputs.values() for b in s.breakpoints})

    def initial(self, x0, p):
        """z at t = 0, after preparing the controllers."""
        u0 = self.u_ff_at(0.0)
        for c in self.controllers:
            c.prepare(self.model, x0, u0, p)
        d0 = [u0[self.model.controls.index(a.control)] for a in self.actuators]
        d0 = [min(max(d, a.lower), a.upper) for d, a in zip(d0, self.actuators)]
        c0 = [np.asarray(c.initial_state(self.model, x0, u0, p), float).ravel() for c in self.controllers]
        return np.concatenate([np.asarray(x0, float), d0, *c0])

    def build(self):
        m = self.model
        nx, npar = len(m.states), len(m.params)
        na = len(self.actuators)
        nc = [len(c.states) for c in self.controllers]
        t = ca.SX.sym("t")
        z = ca.SX.sym("z", nx + na + sum(nc))
        p_loop = ca.SX.sym("p", npar + len(m.controls))
        p = p_loop[:npar]
        x, d = z[:nx], z[nx:nx + na]
        u_ff = [p_loop[npar + i] for i in range(len(m.controls))]
        for name, sig in self.inputs.items():
            i = m.controls.index(name)
            u_ff[i] = u_ff[i] + sig.expr(t)
        act_index = [m.controls.index(a.control) for a in self.actuators]
        u_pre = list(u_ff)
        for k, i in enumerate(act_index):
            u_pre[i] = d[k]
        y_pre = m.f(x, ca.vertcat(*u_pre), p)[1]
        u_cmd = list(u_ff)
        owner = {}
        reported = {}
        offsets = np.cumsum([nx + na] + nc)
        built = [c.build(m, t, x, y_pre, z[offsets[k]:offsets[k + 1]], ca.vertcat(*u_ff), p, ca.vertcat(*u_pre))
                 for k, c in enumerate(self.controllers)]
        for c, (cmds, cdot, rep) in sorted(zip(self.controllers, built), key=lambda cb: cb[0].additive):
            for name, expr in cmds.items():
                i = m.controls.index(name)
                if c.additive:
                    u_cmd[i] = u_cmd[i] + expr
                    continue
                if name in owner:
                    raise GHVInputError(f"controllers: {owner[name]} and {c.name} both command {name!r}")
                owner[name] = c.name
                u_cmd[i] = expr
            reported.update(rep)
        cdots = [e for _, cdot, _ in built for e in cdot]
        u_app = list(u_cmd)
        for k, i in enumerate(act_index):
            u_app[i] = d[k]
        xdot, y = m.f(x, ca.vertcat(*u_app), p)
        ddot = [a.derivative(d[k], u_cmd[i]) for k, (a, i) in enumerate(zip(self.actuators, act_index))]
        zdot = ca.vertcat(xdot, *ddot, *cdots)
        margins = []
        for lim in self.limits:
            sig = self._signal(lim.name)
            own = lim.name in m.states or lim.name in m.outputs
            v = signal_value(m, x, y, lim.name) if own else reported[lim.name]
            scale = sig.scale
            margins.append((v - lim.lower) / scale if np.isfinite(lim.lower) else ca.SX(1.0))
            margins.append((lim.upper - v) / scale if np.isfinite(lim.upper) else ca.SX(1.0))
        rep = ca.vertcat(*[reported[s.name] for s in self.reported]) if self.reported else ca.SX(0, 1)
        outs = [y, ca.vertcat(*u_app), ca.vertcat(*u_cmd), rep, ca.vertcat(*margins) if margins else ca.SX(0, 1)]
        outs = ca.cse(outs)
        zdot = ca.cse(zdot)
        self.F = ca.Function("closed_loop", [t, z, p_loop], [zdot], ["t", "z", "p"], ["zdot"])
        self.G = ca.Function("closed_loop_out", [t, z, p_loop], outs, ["t", "z", "p"],
                             ["y", "u", "u_cmd", "reported", "margins"])
        return self

    def _signal(self, name):
        m = self.model
        if name in m.states:
            return m.states[name]
        if name in m.outputs:
            return m.outputs[name]
        return next(r for r in self.reported if r.name == name)

    def stop_message(self, index, value):
        """Why the run stopped, for margin ``index`` (two per limit: lower, upper) at ``value``."""
        lim = self.limits[index // 2]
        sig = self._signal(lim.name)
        bound = lim.lower if index % 2 == 0 else lim.upper
        k = 1 / DEG if sig.unit == "rad" else 1.0
        unit = "deg" if sig.unit == "rad" else "" if sig.unit == "-" else sig.unit
        side = "lower" if index % 2 == 0 else "upper"
        what = {"validity": "left the aerodynamic data's range", "ground": "reached the ground",
                "limit": "crossed its limit", "vehicle limit": "reached the vehicle's limit",
                "end": "reached the end",
                "empty": "reached the empty weight (no propellant left)"}.get(lim.why, lim.why)
        return (f"{edge_name(sig)} {what} (its {side} bound {bound * k:.4g}{' ' + unit if unit else ''}): "
                f"{value * k:.4g}{' ' + unit if unit else ''}"
                if lim.why != "ground" else f"altitude reached 0 ft ({what})")


def reported_signal(name, unit, description):
    """A Signal for a controller's reported output (its command, its error...)."""
    return Signal(name, unit, 0.1, -np.inf, np.inf, description)
