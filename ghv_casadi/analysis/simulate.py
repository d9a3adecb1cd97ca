"""Time simulation of a :class:`~ghv_casadi.core.model.Model` with fixed-step Runge-Kutta 4.

The step is a CasADi Function and ``N`` steps are chained with ``Function.mapaccum``, so a whole
run is one call into CasADi (no Python loop per step).  Controls are held constant over each step
(zero-order hold).
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.model import Model
from ..errors import GHVInputError


@dataclass(frozen=True)
class Simulation:
    """A simulated trajectory: ``t`` [s] (N+1), ``x`` (N+1, nx), ``u`` (N, nu), ``y`` (N+1, ny)."""

    model: Model
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray

    def state(self, name):
        return self.x[:, self.model.states.index(name)]

    def output(self, name):
        return self.y[:, self.model.outputs.index(name)]


def rk4_step(model):
    """One classical Runge-Kutta step as a ``casadi.Function`` (x, u0, um, u1, p, h) -> x_next.

    ``u0``, ``um`` and ``u1`` are the controls at the step's start, midpoint and end (equal for a
    zero-order hold), ``h`` the step [s].  Built once per model (SX, so the four model calls are
    inlined) and kept on it; chained with ``mapaccum`` and spread over intervals with ``map``, it is
    the one integrator of the library: simulation, the mesh-refinement error estimate and the
    forward check of trajectory solutions.
    """
    cache = model._cache
    if "rk4_step" not in cache:
        nx, nu, npar = len(model.states), len(model.controls), len(model.params)
        x, p, h = ca.SX.sym("x", nx), ca.SX.sym("p", npar), ca.SX.sym("h")
        u0, um, u1 = ca.SX.sym("u0", nu), ca.SX.sym("um", nu), ca.SX.sym("u1", nu)
        f = model.f
        k1 = f(x, u0, p)[0]
        k2 = f(x + h / 2 * k1, um, p)[0]
        k3 = f(x + h / 2 * k2, um, p)[0]
        k4 = f(x + h * k3, u1, p)[0]
        cache["rk4_step"] = ca.Function("rk4", [x, u0, um, u1, p, h], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)],
                                        ["x", "u0", "um", "u1", "p", "h"], ["xnext"])
    return cache["rk4_step"]


def rk4_chain(model, x0, U0, Um, U1, p, h, chains=1):
    """Integrate ``chains`` independent chains of RK4 steps in one CasADi call.

    Parameters
    ----------
    x0 : array (nx, chains)
        The start of each chain.
    U0, Um, U1 : array (nu, chains * steps)
        Controls at the start, midpoint and end of every step, chain after chain.
    p : array (np,)
        Parameters.
    h : array (chains * steps,)
        Step sizes [s].

    Returns
    -------
    numpy.ndarray (nx, chains * steps)
        The state after each step.
    """
    h = np.asarray(h, float).reshape(1, -1)
    steps = h.shape[1] // chains
    if steps < 1 or steps * chains != h.shape[1]:
        raise GHVInputError(f"rk4_chain: {h.shape[1]} steps do not split into {chains} chains")
    acc = rk4_step(model).mapaccum("rk4_chain", steps, [0], [0])
    fn = acc.map(chains) if chains > 1 else acc
    P = np.tile(np.asarray(p, float).reshape(-1, 1), (1, steps * chains))
    return np.asarray(fn(np.asarray(x0, float).reshape(len(model.states), chains), U0, Um, U1, P, h))


def simulate(model, x0, controls, t_final_s, dt_s=0.01, params=None):
    """Simulate from ``x0`` for ``t_final_s`` seconds with RK4 steps of ``dt_s`` (zero-order hold).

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
    X = rk4_chain(model, xv, U, U, U, pv, np.full(n, dt_s))
    X = np.column_stack([xv, X])
    Uy = np.column_stack([U, U[:, -1:]])
    Y = np.asarray(model.f.map(n + 1)(X, Uy, np.tile(pv[:, None], (1, n + 1)))[1])
    return Simulation(model, t, X.T, U.T, Y.T)
