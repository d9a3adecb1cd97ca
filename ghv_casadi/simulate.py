"""Time simulation of a :class:`~ghv_casadi.model.Model` with fixed-step Runge-Kutta 4.

The step is a CasADi Function and ``N`` steps are chained with ``Function.mapaccum``, so a whole
run is one call into CasADi (no Python loop per step).  Controls are held constant over each step
(zero-order hold).
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .errors import GHVInputError


@dataclass(frozen=True)
class Simulation:
    """A simulated trajectory: ``t`` [s] (N+1), ``x`` (N+1, nx), ``u`` (N, nu), ``y`` (N+1, ny)."""

    model: object
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray

    def state(self, name):
        return self.x[:, self.model.states.index(name)]

    def output(self, name):
        return self.y[:, self.model.outputs.index(name)]


def rk4_step(model, dt):
    """``casadi.Function`` (x, u, p) -> x after one RK4 step of ``dt`` seconds."""
    nx, nu, npar = len(model.states), len(model.controls), len(model.params)
    x, u, p = ca.MX.sym("x", nx), ca.MX.sym("u", nu), ca.MX.sym("p", npar)
    f = model.f
    k1 = f(x, u, p)[0]
    k2 = f(x + dt / 2 * k1, u, p)[0]
    k3 = f(x + dt / 2 * k2, u, p)[0]
    k4 = f(x + dt * k3, u, p)[0]
    return ca.Function("rk4", [x, u, p], [x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)], ["x", "u", "p"], ["xnext"])


def simulate(model, x0, controls, t_final_s, dt_s=0.01, params=None):
    """Simulate from ``x0`` for ``t_final_s`` seconds with RK4 steps of ``dt_s``.

    Parameters
    ----------
    x0 : array or mapping
        Initial state (see ``model.states``).
    controls : array, mapping, or callable
        Constant controls, or ``controls(t) -> array`` sampled at the start of each step.
    """
    if not (t_final_s > 0 and dt_s > 0):
        raise GHVInputError(f"t_final_s and dt_s must be positive, got {t_final_s}, {dt_s}")
    n = int(round(t_final_s / dt_s))
    if abs(n * dt_s - t_final_s) > 1e-9 * max(1.0, t_final_s):
        raise GHVInputError(f"t_final_s = {t_final_s} is not a multiple of dt_s = {dt_s}")
    xv = model.states.vector(x0, argname="x0")
    t = np.arange(n + 1) * dt_s
    if callable(controls):
        U = np.column_stack([model.controls.vector(controls(ti), argname="controls(t)") for ti in t[:-1]])
    else:
        U = np.tile(model.controls.vector(controls, argname="controls")[:, None], (1, n))
    pv = model.default_params if params is None else model.params.vector(params, default=model.default_params)
    step = rk4_step(model, dt_s)
    acc = step.mapaccum("sim", n)
    X = np.asarray(acc(xv, U, np.tile(pv[:, None], (1, n))))
    X = np.column_stack([xv, X])
    Uy = np.column_stack([U, U[:, -1:]])
    Y = np.asarray(model.f.map(n + 1)(X, Uy, np.tile(pv[:, None], (1, n + 1)))[1])
    return Simulation(model, t, X.T, U.T, Y.T)
