"""Exact linear models at a trim by automatic differentiation, and finite differences for comparison.

For a quaternion 6-DOF model (states ``u, v, w, q0..q3``) the model's own states are mapped exactly
to the flight-mechanics coordinates of Keshmiri et al. (AIAA 2006-6694): airspeed Vt, angle of
attack alpha, sideslip beta and the 3-2-1 Euler angles phi, theta, psi. With g: x_e -> x_q
(Euler/wind coordinates to model states) and h = g^-1, the dynamics in the new coordinates are x_e'
= J_h(g(x_e)) f(g(x_e), u), built as one CasADi graph, and A = d x_e'/d x_e exactly (no finite
differences). Any named selection of states, inputs and outputs can be linearized; outputs may be
model outputs or coordinates. The default sets are the vehicle's (``model.vehicle.linearization``).

:func:`fd_jacobian` is the method of Keshmiri et al.'s MATLAB linearization ("LIN.m", AIAA
2006-6694): central differences with shrinking steps until three successive estimates agree, kept
for comparison.
"""
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core.signals import TEXT, Record, Signal, column
from ..errors import GHVInputError
from ..physics.eom.rigid_body import is_rigid_body
from ..physics.frames import (
    body_velocity,
    euler_from_quaternion,
    quaternion_from_euler,
    wind_angles,
)

_LON, _LAT = "longitudinal", "lateral"
_EULER_SIGNALS = [
    Signal("airspeed", "ft/s", 1e4, 0, np.inf, "airspeed Vt", _LON, typical=100.0),
    Signal("alpha", "rad", 0.1, -np.pi, np.pi, "angle of attack", _LON),
    Signal("beta", "rad", 0.1, -np.pi / 2, np.pi / 2, "sideslip angle", _LAT),
    Signal("phi", "rad", 1.0, -np.pi, np.pi, "roll angle (3-2-1 Euler)", _LAT),
    Signal("theta", "rad", 1.0, -np.pi / 2, np.pi / 2, "pitch angle (3-2-1 Euler)", _LON),
    Signal("psi", "rad", 1.0, -np.pi, np.pi, "heading (3-2-1 Euler)", _LAT),
]
#: the groups that belong to each partition of a linear model
PARTITIONS = {"longitudinal": ("longitudinal", "engine"), "lateral": ("lateral",)}


class FlightCoordinates:
    """The 6-DOF model in flight-mechanics coordinates (Vt, alpha, beta, phi, theta, psi, p, q, r, ...).

    Attributes
    ----------
    names, units : list of str
        The coordinates: the six above, then the model's other states (p, q, r, position, weight,
        thrust) in the model's order.
    f : casadi.Function
        ``(xe, u, p) -> (xe_dot, y)``.
    to_model, from_model : casadi.Function
        The exact maps between the coordinates and the model's states.
    """

    def __init__(self, model):
        self.model = model
        names = model.states.names
        if not {"u", "v", "w", "q0", "q1", "q2", "q3"} <= set(names):
            raise GHVInputError(f"{model.name}: flight coordinates need a quaternion 6-DOF model")
        rest = [s for s in model.states if s.name not in ("u", "v", "w", "q0", "q1", "q2", "q3")]
        self.signals = _EULER_SIGNALS + rest
        self.names = [s.name for s in self.signals]
        self.units = [s.unit for s in self.signals]
        self.scales = np.array([s.scale for s in self.signals])
        idx = {n: i for i, n in enumerate(names)}
        xe = ca.SX.sym("xe", len(self.signals))
        V, a, b, phi, th, psi = (xe[i] for i in range(6))
        vb = body_velocity(V, a, b)
        qt = quaternion_from_euler(phi, th, psi)
        xq = [None] * len(names)
        for k, n in enumerate(("u", "v", "w")):
            xq[idx[n]] = vb[k]
        for k, n in enumerate(("q0", "q1", "q2", "q3")):
            xq[idx[n]] = qt[k]
        for k, s in enumerate(rest):
            xq[idx[s.name]] = xe[6 + k]
        xq = ca.vertcat(*xq)
        self.to_model = ca.Function("to_model", [xe], [xq])
        xs = ca.SX.sym("x", len(names))
        spd, al, be = wind_angles(xs[[idx["u"], idx["v"], idx["w"]]])
        eul = euler_from_quaternion(xs[[idx["q0"], idx["q1"], idx["q2"], idx["q3"]]])
        back = ca.vertcat(spd, al, be, *eul, *[xs[idx[s.name]] for s in rest])
        self.from_model = ca.Function("from_model", [xs], [back])
        u = ca.SX.sym("u", len(model.controls))
        p = ca.SX.sym("p", len(model.params))
        xdot_q, y = model.f(xq, u, p)
        # chain rule through the inverse map: xe_dot = J_h(xq) xq_dot, exact
        jac_h = ca.Function("jac_h", [xs], [ca.jacobian(self.from_model(xs), xs)])
        xe_dot = ca.mtimes(jac_h(xq), xdot_q)
        self.f = ca.Function("flight_coordinates", [xe, u, p], [xe_dot, y], ["x", "u", "p"], ["xdot", "y"])


@dataclass(frozen=True)
class LinearModel:
    """x' = A x + B u, y = C x + D u about an operating point (deviation variables).

    Units: the state, input and output units listed (rad, ft, ft/s, lbf...), time in s.  The groups
    (``'longitudinal'``, ``'lateral'``, ``'engine'`` or None) and typical sizes of the states, inputs
    and outputs come from the model's signals; :meth:`partition` and the modal analysis read them.
    ``operating_point`` is a :class:`~ghv_casadi.core.signals.Record` of the trim in library units
    (``lin.operating_point.value("altitude")`` [ft]); the files carry it at the edge (``altitude_ft``,
    ``alpha_deg``, ...).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list
    state_units: list
    input_names: list
    input_units: list
    output_names: list
    output_units: list
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    dx0: np.ndarray
    operating_point: Record = None
    metadata: dict = field(default_factory=dict)
    state_groups: list = None
    input_groups: list = None
    output_groups: list = None
    state_typical: list = None

    def groups(self, kind):
        """The groups of the ``'state'``, ``'input'`` or ``'output'`` variables (None where unknown)."""
        names = getattr(self, f"{kind}_names")
        return getattr(self, f"{kind}_groups") or [None] * len(names)

    def partition(self, which="longitudinal"):
        """The longitudinal or lateral-directional sub-model, by the signals' groups.

        States and outputs of the partition's groups (longitudinal: also the engine states; outputs
        of no group go with the longitudinal model); inputs of its group and those of none (e.g.
        elevons, which act in pitch and roll).
        """
        if which not in PARTITIONS:
            raise GHVInputError(f"partition: {which!r} is not 'longitudinal' or 'lateral'")
        keep = PARTITIONS[which]
        si = [i for i, g in enumerate(self.groups("state")) if g in keep]
        ii = [i for i, g in enumerate(self.groups("input")) if g in keep or g is None]
        oi = [i for i, g in enumerate(self.groups("output")) if g in keep or (g is None and which == "longitudinal")]

        def pick(lst, idx):
            return None if lst is None else [lst[i] for i in idx]

        return LinearModel(self.A[np.ix_(si, si)], self.B[np.ix_(si, ii)], self.C[np.ix_(oi, si)],
                           self.D[np.ix_(oi, ii)], pick(self.state_names, si), pick(self.state_units, si),
                           pick(self.input_names, ii), pick(self.input_units, ii), pick(self.output_names, oi),
                           pick(self.output_units, oi), self.x0[si], self.u0[ii], self.y0[oi], self.dx0[si],
                           self.operating_point.extended([column("partition", TEXT)], {"partition": which}),
                           self.metadata,
                           pick(self.groups("state"), si), pick(self.groups("input"), ii),
                           pick(self.groups("output"), oi), pick(self.state_typical, si))

    def eigenvalues(self):
        return np.linalg.eigvals(self.A)


def flight_coordinates(model):
    """The model's :class:`FlightCoordinates` (built once, kept on the model), or None for a model
    that is not a rigid body (:func:`~ghv_casadi.physics.eom.rigid_body.is_rigid_body`)."""
    if not is_rigid_body(model):
        return None
    return model.cached("flight_coordinates", lambda: FlightCoordinates(model))


_coordinates = flight_coordinates


def _jacobian_function(model, coords, states, inputs, outputs):
    key = (tuple(states), tuple(inputs), tuple(outputs))
    store = model.cached("lin_functions", dict)
    if key in store:
        return store[key]
    if coords is None:
        f, names = model.f, model.states.names
        nx = len(names)
    else:
        f, names = coords.f, coords.names
        nx = len(names)
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", len(model.controls))
    p = ca.SX.sym("p", len(model.params))
    xdot, y = f(x, u, p)
    si = [names.index(n) for n in states]
    ui = [model.controls.index(n) for n in inputs]
    yexpr = []
    for n in outputs:
        yexpr.append(x[names.index(n)] if n in names else y[model.outputs.index(n)])   # coordinates: exact
    yv = ca.vertcat(*yexpr) if yexpr else ca.SX(0, 1)
    xs, us = x[si], u[ui]
    fn = ca.Function("lin", [x, u, p], [ca.jacobian(xdot[si], xs), ca.jacobian(xdot[si], us), ca.jacobian(yv, xs),
                                        ca.jacobian(yv, us), xdot[si], yv, x[si]])
    store[key] = fn
    return fn


#: the operating point's columns after the trim's flight quantities
OPERATING_POINT = [column("status", TEXT), column("max_residual", "-"), column("mode", TEXT),
                   column("xcg", "ft", "c.g. station"), column("trim_mode", TEXT), column("solver_status", TEXT)]


def _operating_point(result):
    """(coordinates or None, dynamics Function, coordinate signals, state at the trim in them)."""
    model = result.model
    coords = _coordinates(model)
    if coords is not None:
        return coords, coords.f, coords.signals, np.asarray(coords.from_model(result.x)).ravel()
    return None, model.f, list(model.states), result.x.copy()


def linearize(result, states=None, inputs=None, outputs=None):
    """The exact linear model at a trim.

    Parameters
    ----------
    result : TrimResult
        The operating point (``result.model`` is the model).
    states, inputs, outputs : list of str, optional
        Names; default: the vehicle's sets (``model.vehicle.linearization``: for the GHV those of
        Keshmiri et al., AIAA 2006-6694), else all states and controls and no outputs.  Names that
        the model lacks are left out of a default set (e.g. ``thrust_state`` without an engine lag).

    Returns
    -------
    LinearModel
    """
    model = result.model
    coords, _, signals, xfull = _operating_point(result)
    names = [s.name for s in signals]
    sets = model.vehicle.linearization
    known = set(names) | set(model.outputs.names)
    if states is None:
        states = [n for n in sets.get("states") or names if n in names]
    if inputs is None:
        inputs = [n for n in sets.get("inputs") or model.controls.names if n in model.controls]
    if outputs is None:
        outputs = [n for n in sets.get("outputs") or () if n in known]
    for kind, chosen in (("states", states), ("inputs", inputs), ("outputs", outputs)):
        if len(set(chosen)) != len(chosen):
            dup = sorted({n for n in chosen if chosen.count(n) > 1})
            raise GHVInputError(f"linearize: {kind}: {', '.join(dup)} given more than once")
    for n in states:
        if n not in names:
            raise GHVInputError(f"linearize: unknown state {n!r}; valid: {', '.join(names)}")
    for n in inputs:
        model.controls.index(n)
    for n in outputs:
        if n not in known:
            raise GHVInputError(f"linearize: unknown output {n!r}; valid: the model outputs or the states")
    by_name = {s.name: s for s in signals}
    fn = _jacobian_function(model, coords, states, inputs, outputs)
    A, B, C, D, dx0, y0, x0 = (np.asarray(v, dtype=float) for v in fn(xfull, result.u, result.p))
    out_signals = [model.outputs[n] if n in model.outputs else by_name[n] for n in outputs]
    summary = result.summary()
    op = Record([summary.columns[n] for n in ("mach", "altitude", "velocity", "dynamic_pressure", "alpha", "theta",
                                             "weight")], summary.rows[0])
    op = op.extended(OPERATING_POINT, {"status": result.status, "max_residual": result.max_residual,
                                       "mode": result.spec.mode, "xcg": result.value("xcg"),
                                       "trim_mode": result.spec.mode, "solver_status": result.solver_status})
    return LinearModel(A.reshape(len(states), len(states)), B.reshape(len(states), len(inputs)),
                       C.reshape(len(outputs), len(states)), D.reshape(len(outputs), len(inputs)),
                       list(states), [by_name[n].unit for n in states], list(inputs),
                       [model.controls[n].unit for n in inputs], list(outputs), [s.unit for s in out_signals],
                       x0.ravel(), result.u[[model.controls.index(n) for n in inputs]], y0.ravel(), dx0.ravel(),
                       op, {"model": model.name, "vehicle": model.vehicle.name, **model.info},
                       [by_name[n].group for n in states], [model.controls[n].group for n in inputs],
                       [s.group for s in out_signals], [by_name[n].typical for n in states])


def fd_jacobian(fun, x0, rel_step=1e-2, shrink=4.0, rtol=1e-6, max_halvings=30):
    """Jacobian of ``fun`` at ``x0`` by Keshmiri et al.'s method ("LIN.m", AIAA 2006-6694).

    Central differences with step h_j = rel_step * max(1, |x_j|), shrunk by ``shrink`` until three
    successive estimates of the column agree within ``rtol`` (relative to the column's size); the
    last estimate is returned.  Returns (J, number of function evaluations).
    """
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(fun(x0), dtype=float)
    J = np.zeros((f0.size, x0.size))
    evals = 1
    for j in range(x0.size):
        h = rel_step * max(1.0, abs(x0[j]))
        history = []
        for _ in range(max_halvings):
            e = np.zeros_like(x0)
            e[j] = h
            col = (np.asarray(fun(x0 + e)) - np.asarray(fun(x0 - e))) / (2 * h)
            evals += 2
            history.append(col)
            if len(history) >= 3:
                a, b, c = history[-3:]
                size = max(np.abs(c).max(), 1e-12)
                if np.abs(a - b).max() <= rtol * size and np.abs(b - c).max() <= rtol * size:
                    break
            h /= shrink
        J[:, j] = history[-1]
    return J, evals


def linearize_fd(result, states=None, inputs=None, **kw):
    """A and B at a trim by :func:`fd_jacobian` (central differences), in the same coordinates as
    :func:`linearize`; returns (A, B, evaluations)."""
    lin = linearize(result, states, inputs, outputs=[])
    model = result.model
    _, f, signals, xfull = _operating_point(result)
    names = [s.name for s in signals]
    si = [names.index(n) for n in lin.state_names]
    ui = [model.controls.index(n) for n in lin.input_names]

    def fx(xs):
        x = xfull.copy()
        x[si] = xs
        return np.asarray(f(x, result.u, result.p)[0]).ravel()[si]

    def fu(us):
        u = result.u.copy()
        u[ui] = us
        return np.asarray(f(xfull, u, result.p)[0]).ravel()[si]

    A, na = fd_jacobian(fx, xfull[si], **kw)
    B, nb = fd_jacobian(fu, result.u[ui], **kw)
    return A, B, na + nb
