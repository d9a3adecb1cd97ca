"""Receding-horizon guidance (NMPC) along a plan, on CasADi's bundled fatrop (issue 25, item 2).

At each guidance step the vehicle's point-mass model (the plan's own, its nominal parameters) is
flown ahead over a horizon of ``stages`` stages of ``stage_s`` seconds (``substeps`` RK4 steps each,
the guidance controls held over a stage, the other controls on the plan's schedule), and the
guidance controls are chosen to minimise

    sum_k=1..N  sum_i ((x_i,k - x_i,plan(t + k h)) / e_i)^2  +  sum_k=0..N-1 sum_j ((u_j,k - u_j,plan) / c_j)^2

within the controls' bounds (the stages past the plan's end track nothing): the tracked states and
Bryson's scales ``e_i``, ``c_j`` of the TV-LQR (:data:`~ghv_casadi.control.tracking.ERROR_SCALES`,
:data:`~ghv_casadi.control.tracking.CONTROL_SCALES`), so the two guidance laws weigh the errors
alike and differ in what they see: the LQR the linearization at the plan's sample now, the NMPC the
nonlinear model over the horizon and the control limits. The first stage's controls are flown
(sample and hold) until the next step, whose solve starts from this one's solution shifted by a
stage.

The NLP is multiple shooting in stage order (x_0, u_0, x_1, u_1, ..., x_N; x_k+1 = F(x_k, u_k) an
explicit step), the layout fatrop's Riccati recursion needs (``structure_detection = 'auto'``; the
library's Hermite-Simpson collocation is implicit and cannot be given to fatrop:
``bench/bench_fatrop.py``).  ``solver='ipopt'`` solves the same NLP with IPOPT (MUMPS) for comparison.

:func:`track_point_mass` flies a guidance law (this one, or :class:`LqrLaw`, the TV-LQR's
``u_plan + K (x_plan - x)``) on a point-mass "truth" with other parameters than the plan's (a
dispersed vehicle): the measurement of issue 25's item 2, accuracy and cost a step against the TV-LQR
(``bench/bench_nmpc.py``, docs/simulation.md).  Not flown in the 6-DOF: the closed-loop simulation
is one compiled graph, and an NLP solved every step is not part of it.
"""
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..analysis.simulate import rk4_step
from ..errors import GHVInputError
from .tracking import CONTROL_SCALES, ERROR_SCALES, TRACKED

SOLVERS = ("fatrop", "ipopt")


def _bounds(model, controls, bounds):
    """(lower, upper) arrays of ``controls``: ``bounds`` ``{control: (lower, upper)}``, else the model's."""
    bounds = dict(bounds or {})
    lim = [bounds.get(c, (model.controls[c].lower, model.controls[c].upper)) for c in controls]
    return np.array([a for a, _ in lim], float), np.array([b for _, b in lim], float)


@dataclass
class HorizonSolve:
    """One guidance step: ``u`` the guidance controls flown (library units, in
    :attr:`RecedingHorizon.controls` order), ``iterations``, ``solve_s`` [s] the wall time of the
    solve, ``success`` whether the solver converged (its last iterate is flown when not)."""

    u: np.ndarray
    iterations: int
    solve_s: float
    success: bool


class RecedingHorizon:
    """NMPC along the plan ``(t, x, u)`` (the point-mass ``model``'s states and controls at the times
    ``t`` [s], library units) with the model's parameters ``params`` (see the module docstring).

    ``controls``: the guidance controls (the others follow the plan); ``bounds``: ``{control: (lower,
    upper)}`` (default the model's); ``stages`` x ``stage_s``: the horizon [s]; ``solver``:
    :data:`SOLVERS`; ``max_iter``: a step's iteration limit."""

    def __init__(self, model, params, t, x, u, controls=("alpha", "throttle"), states=TRACKED, bounds=None,
                 stages=10, stage_s=2.0, substeps=2, solver="fatrop", max_iter=50, error_scales=None,
                 control_scales=None):
        if solver not in SOLVERS:
            raise GHVInputError(f"solver: {solver!r} is not one of {', '.join(SOLVERS)}")
        stages, substeps = int(stages), int(substeps)
        if stages < 1 or substeps < 1 or not stage_s > 0:
            raise GHVInputError("receding horizon: stages >= 1, substeps >= 1 and stage_s > 0 are required")
        self.model, self.params = model, np.asarray(params, float)
        self.t, self.x, self.u = np.asarray(t, float), np.asarray(x, float), np.asarray(u, float)
        self.controls, self.states = tuple(controls), tuple(states)
        self.stages, self.stage_s, self.solver = stages, float(stage_s), solver
        es = {**ERROR_SCALES, **(error_scales or {})}
        cs = {**CONTROL_SCALES, **(control_scales or {})}
        nx, nu = len(model.states), len(model.controls)
        self._ig = [model.controls.index(c) for c in self.controls]
        self._io = [j for j in range(nu) if j not in self._ig]
        self._ix = [model.states.index(s) for s in self.states]
        sx = np.asarray(model.states.scales, float)
        sg = np.array([cs[c] for c in self.controls])
        self._sx, self._sg = sx, sg
        lo, hi = self.lower, self.upper = _bounds(model, self.controls, bounds)

        # one stage: substeps RK4 steps (the library's, on the scaled state), the guidance controls held
        xs, ug, uo = ca.SX.sym("x", nx), ca.SX.sym("ug", len(self._ig)), ca.SX.sym("uo", len(self._io))
        full = [None] * nu
        for k, j in enumerate(self._ig):
            full[j] = ug[k] * sg[k]
        for k, j in enumerate(self._io):
            full[j] = uo[k]
        uf, p, step = ca.vertcat(*full), ca.DM(self.params), rk4_step(model)
        z = xs * sx
        for _ in range(substeps):
            z = step(z, uf, uf, uf, p, self.stage_s / substeps)
        F = ca.Function("stage", [xs, ug, uo], [z / sx])

        opti = ca.Opti()
        self._X, self._U = [], []
        for k in range(stages + 1):                        # stage order: x_k, then u_k
            self._X.append(opti.variable(nx))
            if k < stages:
                self._U.append(opti.variable(len(self._ig)))
        self._x0 = opti.parameter(nx)
        self._xref = opti.parameter(len(self._ix), stages)
        self._uref = opti.parameter(len(self._ig), stages)
        self._uoth = opti.parameter(len(self._io), stages)
        self._w = opti.parameter(stages)                   # 1 inside the plan, 0 past its end
        e = np.array([es[s] for s in self.states]) / sx[self._ix]     # the error scales in scaled units
        J = 0
        for k in range(stages):
            opti.subject_to(self._X[k + 1] == F(self._X[k], self._U[k], self._uoth[:, k]))
            if k == 0:
                opti.subject_to(self._X[0] == self._x0)
            opti.subject_to(opti.bounded(lo / sg, self._U[k], hi / sg))
            J += self._w[k] * ca.sumsqr((self._X[k + 1][self._ix] - self._xref[:, k]) / e)
            J += ca.sumsqr(self._U[k] - self._uref[:, k])
        opti.minimize(J)
        common = {"expand": True, "print_time": False}
        if solver == "fatrop":
            opts = {**common, "structure_detection": "auto", "debug": False, "fatrop.print_level": 0,
                    "fatrop.max_iter": int(max_iter), "fatrop.tol": 1e-6}
        else:
            opts = {**common, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.max_iter": int(max_iter),
                    "ipopt.tol": 1e-6}
        opti.solver(solver, opts)
        self._opti = opti
        self._warm = None

    def _plan_at(self, times):
        """The plan's states and controls at ``times`` [s] (held at its ends) -> (x, u)."""
        tt = np.clip(times, self.t[0], self.t[-1])
        x = np.array([np.interp(tt, self.t, row) for row in self.x])
        u = np.array([np.interp(tt, self.t, row) for row in self.u])
        return x, u

    def step(self, t_s, x_now):
        """The guidance controls at plan time ``t_s`` [s] from the measured state ``x_now`` (all the
        model's states, library units) -> :class:`HorizonSolve`."""
        N, h = self.stages, self.stage_s
        ahead = t_s + h * np.arange(1, N + 1)
        xr, ur = self._plan_at(ahead)
        _, uk = self._plan_at(t_s + h * np.arange(N))
        opti, sx, sg = self._opti, self._sx, self._sg
        x0 = np.asarray(x_now, float) / sx
        opti.set_value(self._x0, x0)
        opti.set_value(self._xref, xr[self._ix] / sx[self._ix, None])
        opti.set_value(self._uref, uk[self._ig] / sg[:, None])
        opti.set_value(self._uoth, uk[self._io])
        # past the plan's end nothing is tracked (the plan held there is no path to fly)
        opti.set_value(self._w, (ahead <= self.t[-1] + 1e-9).astype(float))
        if self._warm is None:                            # the plan from the state now
            X0 = np.column_stack([x0] + [xr[:, k] / sx for k in range(N)])
            U0 = uk[self._ig] / sg[:, None]
        else:                                             # the last solution, a stage on
            Xp, Up = self._warm
            X0 = np.column_stack([x0, Xp[:, 2:], Xp[:, -1:]])
            U0 = np.column_stack([Up[:, 1:], Up[:, -1:]])
        for k in range(N + 1):
            opti.set_initial(self._X[k], X0[:, k])
            if k < N:
                opti.set_initial(self._U[k], U0[:, k])
        start = time.perf_counter()
        try:
            sol = opti.solve()
        except RuntimeError:                              # not converged: its last iterate is flown
            sol = opti.debug
        wall = time.perf_counter() - start
        stats = sol.stats()
        X = np.column_stack([np.asarray(sol.value(v)).reshape(-1) for v in self._X])
        U = np.column_stack([np.asarray(sol.value(v)).reshape(-1) for v in self._U])
        self._warm = (X, U)
        u = np.clip(U[:, 0] * sg, self.lower, self.upper)
        return HorizonSolve(u, int(stats.get("iter_count", -1)), wall, bool(stats.get("success", False)))


class LqrLaw:
    """The TV-LQR tracker's law on the point mass: u = u_plan(t) + K(t) (x_plan(t) - x) over the
    design's tracked states (:class:`~ghv_casadi.control.tracking.TrackingDesign`, its samples
    interpolated linearly in time), within ``bounds`` (``{control: (lower, upper)}``)."""

    def __init__(self, design, model, bounds=None):
        self.design, self.model = design, model
        self.controls = tuple(design.controls)
        self._ix = [model.states.index(s) for s in design.states]
        self.lower, self.upper = _bounds(model, self.controls, bounds)

    def step(self, t_s, x_now):
        d = self.design
        t = float(np.clip(t_s, d.t[0], d.t[-1]))
        xp = np.array([np.interp(t, d.t, row) for row in d.x_plan])
        up = np.array([np.interp(t, d.t, row) for row in d.u_plan])
        K = np.array([[np.interp(t, d.t, d.K[:, j, i]) for i in range(len(d.states))]
                      for j in range(len(d.controls))])
        err = xp - np.asarray(x_now, float)[self._ix]
        if "heading" in d.states:
            i = d.states.index("heading")
            err[i] = np.arctan2(np.sin(err[i]), np.cos(err[i]))
        start = time.perf_counter()
        u = np.clip(up + K @ err, self.lower, self.upper)
        return HorizonSolve(u, 0, time.perf_counter() - start, True)


def track_point_mass(model, params, t, x, u, law, period_s=1.0, dt_s=0.1, x0=None):
    """Fly the point-mass ``model`` with ``params`` (the "truth": e.g. a dispersed vehicle's) from the
    plan's first state (or ``x0``) to the plan's end under ``law`` (a :class:`RecedingHorizon` or
    :class:`LqrLaw`, asked every ``period_s`` [s], its controls held between; the other controls on
    the plan's schedule), RK4 at ``dt_s`` -> ``{'t_s', 'x', 'u', 'y', 'steps'}`` (x, u, y: arrays a
    sample a column; ``steps``: the law's :class:`HorizonSolve` list).  The plan's times ``t``
    [s] start the flight at its t[0]."""
    t = np.asarray(t, float)
    x, u = np.asarray(x, float), np.asarray(u, float)
    per = int(round(period_s / dt_s))
    if per < 1 or abs(per * dt_s - period_s) > 1e-9:
        raise GHVInputError(f"period_s = {period_s} is not a whole number of steps dt_s = {dt_s}")
    step, p = rk4_step(model), np.asarray(params, float)
    ig = [model.controls.index(c) for c in law.controls]
    n = int(np.floor((t[-1] - t[0]) / dt_s + 1e-9))
    xk = np.array(x[:, 0] if x0 is None else x0, float)
    T, X, U, steps = [], [], [], []
    ug = None
    for k in range(n + 1):
        tk = t[0] + k * dt_s
        uk = np.array([np.interp(tk, t, row) for row in u])
        if k % per == 0:
            s = law.step(tk, xk)
            steps.append(s)
            ug = s.u
        uk[ig] = ug
        T.append(tk)
        X.append(xk)
        U.append(uk)
        if k == n:
            break
        xk = np.asarray(step(xk, uk, uk, uk, p, dt_s)).reshape(-1)
        if not np.all(np.isfinite(xk)):
            break
    X, U = np.array(X).T, np.array(U).T
    Y = np.asarray(model.f.map(X.shape[1])(X, U, np.repeat(p[:, None], X.shape[1], axis=1))[1])
    return {"t_s": np.array(T), "x": X, "u": U, "y": Y, "steps": steps}
