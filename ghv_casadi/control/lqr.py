"""Linear-quadratic regulator on the exact linear model at a trim.

:func:`design_lqr` solves the continuous algebraic Riccati equation (``scipy.linalg.solve_continuous_are``)
for ``A, B`` of a :class:`~ghv_casadi.analysis.linearize.LinearModel` restricted to chosen states and
inputs; an input may be a model control or a control axis ('pitch', 'roll', 'yaw': its column is the
weighted sum of the surfaces' columns, ``Vehicle.control_axes``).  :class:`LQR` flies the law::

    u = u_trim + M (-K (z - z_trim))

with ``z`` the chosen flight coordinates (airspeed, alpha, theta, q, altitude, ...) computed from the
model's states in the graph and ``M`` the axis-to-surface map.
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg

from ..analysis.closed_loop import Controller, Parameter, reported_signal
from ..analysis.linearize import flight_coordinates
from ..errors import GHVInputError
from .axes import axis_map


@dataclass(frozen=True)
class LQRDesign:
    """K (n_inputs x n_states), the design's states and inputs, the closed-loop eigenvalues
    eig(A - B K) [1/s], and the trim point (z_trim in the states' units, u_trim per input)."""

    K: np.ndarray
    states: list
    inputs: list
    A: np.ndarray
    B: np.ndarray
    eigenvalues: np.ndarray
    z_trim: np.ndarray
    u_trim: np.ndarray


def _weights(name, w, n):
    w = np.asarray(w, float)
    if w.ndim == 1:
        w = np.diag(w)
    if w.shape != (n, n) or not np.all(np.isfinite(w)):
        raise GHVInputError(f"{name}: need {n} finite weights (or an {n}x{n} matrix)")
    return w


def input_column(lin, model, name):
    """B column of ``name`` (a control of the linear model, or a control axis of the vehicle)."""
    if name in lin.input_names:
        return lin.B[:, lin.input_names.index(name)], lin.u0[lin.input_names.index(name)]
    if model is not None and name in model.vehicle.control_axes:
        col, u0 = np.zeros(lin.A.shape[0]), 0.0
        for c, w in axis_map(model, name).items():
            if c not in lin.input_names:
                raise GHVInputError(f"lqr: the linear model has no input {c!r} for the {name} axis")
            col += w * lin.B[:, lin.input_names.index(c)]
        return col, u0
    raise GHVInputError(f"lqr: {name!r} is neither an input of the linear model ({', '.join(lin.input_names)}) "
                        "nor a control axis")


def design_lqr(lin, states, inputs, Q, R, model=None):
    """LQR gains for the linear model ``lin`` on ``states`` and ``inputs``.

    Q, R : diagonal weights (sequences) or matrices, in the states' and inputs' internal units.
    """
    for s in states:
        if s not in lin.state_names:
            raise GHVInputError(f"lqr: {s!r} is not a state of the linear model ({', '.join(lin.state_names)})")
    idx = [lin.state_names.index(s) for s in states]
    A = lin.A[np.ix_(idx, idx)]
    cols = [input_column(lin, model, n) for n in inputs]
    B = np.column_stack([c for c, _ in cols])[idx]
    Qm, Rm = _weights("Q", Q, len(states)), _weights("R", R, len(inputs))
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Qm, Rm)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise GHVInputError(f"lqr: no stabilising solution ({exc}); is (A, B) stabilisable?") from None
    K = np.linalg.solve(Rm, B.T @ P)
    return LQRDesign(K, list(states), list(inputs), A, B, np.linalg.eigvals(A - B @ K), lin.x0[idx],
                     np.array([u for _, u in cols]))


def local_design(model, x, u, p, states, inputs, Q, R):
    """LQR at any point (not only a trim): A, B of the flight coordinates at (x, u, p) by AD."""
    fc = _coordinates(model)
    xe = np.asarray(fc.from_model(np.asarray(x, float))).ravel()
    X, U = ca.SX.sym("x", len(xe)), ca.SX.sym("u", len(model.controls))
    xd = fc.f(X, U, ca.DM(np.asarray(p, float)))[0]
    A, B = (np.asarray(v) for v in ca.Function("ab", [X, U], [ca.jacobian(xd, X), ca.jacobian(xd, U)])(xe, u))
    lin = _Local(A, B, list(fc.names), list(model.controls.names), xe, np.asarray(u, float))
    return design_lqr(lin, states, inputs, Q, R, model)


@dataclass(frozen=True)
class _Local:
    A: np.ndarray
    B: np.ndarray
    state_names: list
    input_names: list
    x0: np.ndarray
    u0: np.ndarray


def _coordinates(model):
    fc = flight_coordinates(model)
    if fc is None:
        raise GHVInputError(f"{model.name}: flight coordinates need a rigid-body (6-DOF) model")
    return fc


def coordinates_expr(model, x, names):
    """The flight coordinates ``names`` (airspeed, alpha, beta, phi, theta, psi or a state) of state ``x``."""
    fc = _coordinates(model)
    z = fc.from_model(x)
    return ca.vertcat(*[z[fc.names.index(n)] for n in names])


def spread_increments(model, inputs, du, base):
    """``{control: base[control] + w du[k]}`` for each input ``k``: a control, or a control axis spread
    over its surfaces with their weights (surfaces shared by two axes receive both)."""
    cmds = {}
    for k, n in enumerate(inputs):
        targets = axis_map(model, n) if n in model.vehicle.control_axes else {n: 1.0}
        for ctl, w in targets.items():
            cmds[ctl] = cmds.get(ctl, base[model.controls.index(ctl)]) + w * du[k]
    return cmds


class LQR(Controller):
    """Fly an :class:`LQRDesign` (``u = u_ff + M(-K(z - z_trim))``; u_ff should be the trim's controls).

    From a scenario file (``type = "lqr"``) it is designed at the initial condition by
    :func:`local_design` on the given states and inputs (controls or control axes)."""

    kind = "lqr"
    parameters = (
        Parameter("states", "names", unit="", required=True, description="the fed-back states (or coordinates)"),
        Parameter("inputs", "names", unit="", required=True, description="the commanded controls or control axes"),
        Parameter("Q", "numbers", unit="1/(state unit)^2", required=True, description="state weights"),
        Parameter("R", "numbers", unit="1/(input unit)^2", required=True, description="input weights"),
    )

    @classmethod
    def from_parameters(cls, model, x0, u0, p, states, inputs, Q, R):
        return cls(local_design(model, x0, u0, p, states, inputs, Q, R))

    def __init__(self, design, name="lqr"):
        self.design, self.name = design, name
        self.outputs = self._increments(lambda n: "rad" if n in ("pitch", "roll", "yaw") else "-")

    def prepare(self, model, x0, u0, p):
        # each increment in its input's unit: a control's own, a control axis' (a deflection) rad
        self.outputs = self._increments(lambda n: model.controls[n].unit if n in model.controls else "rad")

    def _increments(self, unit_of):
        return tuple(reported_signal(f"{n}_lqr", unit_of(n), f"LQR increment on {n}") for n in self.design.inputs)

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        d = self.design
        dz = coordinates_expr(model, x, d.states) - ca.DM(d.z_trim)
        du = -ca.mtimes(ca.DM(d.K), dz)
        return spread_increments(model, d.inputs, du, u_ff), [], {f"{n}_lqr": du[k] for k, n in enumerate(d.inputs)}

    def describe(self):
        return {"controller": self.name, "states": self.design.states, "inputs": self.design.inputs,
                "K": self.design.K.tolist(),
                "eigenvalues": [[float(e.real), float(e.imag)] for e in self.design.eigenvalues]}
