"""Time simulation of a :class:`~ghv_casadi.core.model.Model`, open or closed loop.

Two integrators:

* ``'rk4'``: fixed-step classical Runge-Kutta 4.  The step is a CasADi Function and ``N`` steps
  are chained with ``Function.mapaccum``, so a whole run is one call into CasADi (no Python loop
  per step); long runs of large models are compiled to native code (see :mod:`ghv_casadi.core.cache`).
* ``'cvodes'``: SUNDIALS CVODES through ``casadi.integrator`` (BDF with Newton iterations, or Adams),
  relative and absolute tolerances as options, output on the requested time grid.

Inputs are signals of time (:mod:`ghv_casadi.analysis.inputs`) added to base controls; actuators
and flight controllers are integrated with the vehicle (:mod:`ghv_casadi.analysis.closed_loop`).
A stop event (leaving the aero data's validity box, the ground, an output limit, a non-finite
state, an integrator failure) ends the run at that time: the result says why and holds the
trajectory up to there; it is not an exception.
"""
import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core.interrupt import check
from ..core.model import Model
from ..errors import GHVInputError
from .closed_loop import ClosedLoop

METHODS = ("rk4", "cvodes")
#: a run estimated to take longer than this [s] in CasADi's virtual machine is compiled (compile='auto')
COMPILE_ABOVE_S = 0.5
#: VM cost estimate [s per instruction]
_VM_S_PER_INSTRUCTION = 7e-9


@dataclass(frozen=True)
class Simulation:
    """A simulated trajectory, sampled at ``t`` [s] (n samples).

    Attributes
    ----------
    x : (n, nx) states; u : (n, nu) controls applied (actuator positions for actuated channels);
    u_command : (n, nu) controls commanded; y : (n, ny) model outputs;
    z : (n, nz) the whole simulation state (states, actuator positions, controller states);
    reported : (n, nr) the controllers' reported signals (their commands), each a Signal (name, unit)
        of ``reported_signals``, in library units.
    status : 'completed' or 'stopped'; stop_reason : str or None; info : dict (method, steps, wall time).
    """

    model: Model
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    u_command: np.ndarray = None
    z: np.ndarray = None
    z_names: list = field(default_factory=list)
    reported: np.ndarray = None
    reported_signals: list = field(default_factory=list)
    status: str = "completed"
    stop_reason: str = None
    info: dict = field(default_factory=dict)

    @property
    def reported_names(self):
        return [s.name for s in self.reported_signals]

    def state(self, name):
        return self.x[:, self.model.states.index(name)]

    def output(self, name):
        return self.y[:, self.model.outputs.index(name)]

    def control(self, name):
        return self.u[:, self.model.controls.index(name)]

    def signal(self, name):
        """Any state, output, control (as applied, after the actuators), simulation state
        (``<control>_position``, controller states) or reported signal."""
        if name in self.model.states:
            return self.state(name)
        if name in self.model.outputs:
            return self.output(name)
        if name in self.model.controls:
            return self.control(name)
        if name in self.reported_names:
            return self.reported[:, self.reported_names.index(name)]
        if name in self.z_names:
            return self.z[:, self.z_names.index(name)]
        raise GHVInputError(f"simulation: no signal {name!r}")

    @property
    def final_time_s(self):
        return float(self.t[-1])


def rk4_step(model):
    """One classical Runge-Kutta step as a ``casadi.Function`` (x, u0, um, u1, p, h) -> x_next.

    ``u0``, ``um`` and ``u1`` are the controls at the step's start, midpoint and end (equal for a
    zero-order hold), ``h`` the step [s].  Built once per model (SX, so the four model calls are
    inlined) and kept on it; chained with ``mapaccum`` and spread over intervals with ``map``, it is
    the one integrator of the library: simulation, the mesh-refinement error estimate and the
    forward check of trajectory solutions.
    """
    def build():
        nx, nu, npar = len(model.states), len(model.controls), len(model.params)
        x, p, h = ca.SX.sym("x", nx), ca.SX.sym("p", npar), ca.SX.sym("h")
        u0, um, u1 = ca.SX.sym("u0", nu), ca.SX.sym("um", nu), ca.SX.sym("u1", nu)
        f = model.f
        k1 = f(x, u0, p)[0]
        k2 = f(x + h / 2 * k1, um, p)[0]
        k3 = f(x + h / 2 * k2, um, p)[0]
        k4 = f(x + h * k3, u1, p)[0]
        return ca.Function("rk4", [x, u0, um, u1, p, h], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)],
                           ["x", "u0", "um", "u1", "p", "h"], ["xnext"])
    return model.cached("rk4_step", build)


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


def simulate(model, x0, controls=None, t_final_s=10.0, dt_s=0.01, params=None, *, inputs=None,
             controllers=(), actuators=(), method="rk4", output_dt_s=None, rtol=1e-8, atol=1e-8,
             limits=(), validity=False, compile="auto", lmm="bdf", progress=None):
    """Simulate from ``x0`` for ``t_final_s`` seconds (a :class:`Simulator` built and run once).

    Parameters
    ----------
    x0 : array or mapping
        Initial state (see ``model.states``).
    controls : array or mapping
        Base controls (e.g. a trim's), internal units; the input signals are added to them.
    t_final_s, dt_s : float
        Duration and (for 'rk4') step [s]; the duration must be a whole number of steps.
    inputs : dict, optional
        ``{control: InputSignal}`` (:mod:`ghv_casadi.analysis.inputs`).
    controllers : sequence of Controller
    actuators : sequence of Actuator or None
        ``()`` (default) for none, ``None`` for the vehicle's (``model.vehicle.actuators``).
    method : {'rk4', 'cvodes'}
    output_dt_s : float, optional
        Output sampling [s] (default: every step for 'rk4', ``dt_s`` for 'cvodes'); a whole number of steps.
    rtol, atol : float
        CVODES tolerances.
    limits : sequence of Limit
        Extra stop events (:class:`~ghv_casadi.analysis.closed_loop.Limit`).
    validity : bool
        Also stop on leaving the vehicle's validity box (``model.vehicle.validity``).
    compile : 'auto', True or False
        Compile the RK4 step to native code ('auto': when the run would take > 1 s in the VM).
    lmm : {'bdf', 'adams'}
        CVODES' linear multistep method.
    progress : callable, optional
        ``progress(t_s, t_final_s)`` after each chunk of the run.

    Returns
    -------
    Simulation
    """
    sim = Simulator(model, x0, controls, params, inputs=inputs, controllers=controllers, actuators=actuators,
                    method=method, dt_s=dt_s, output_dt_s=output_dt_s, rtol=rtol, atol=atol, limits=limits,
                    validity=validity, compile=compile, lmm=lmm)
    return sim.run(t_final_s, progress=progress)


def _positive(name, v):
    if not (isinstance(v, (int, float, np.floating)) and np.isfinite(v) and v > 0):
        raise GHVInputError(f"{name}: a positive number is required, got {v!r}")
    return float(v)


class Simulator:
    """A closed loop built (and, for RK4, compiled) once, run as often as needed.

    The controllers are designed at ``x0`` (their :meth:`~.closed_loop.Controller.prepare`); a run
    may start elsewhere (``run(..., x0=...)``).  Arguments as :func:`simulate`.  ``build_s`` and
    ``compile_s`` [s] say what the construction cost.
    """

    def __init__(self, model, x0, controls=None, params=None, *, inputs=None, controllers=(), actuators=(),
                 method="rk4", dt_s=0.01, output_dt_s=None, rtol=1e-8, atol=1e-8, limits=(), validity=False,
                 compile="auto", lmm="bdf"):
        if method not in METHODS:
            raise GHVInputError(f"method: {method!r} is not one of {', '.join(METHODS)}")
        if lmm not in ("bdf", "adams"):
            raise GHVInputError(f"lmm: {lmm!r} is not one of bdf, adams")
        self.method, self.lmm, self.compile = method, lmm, compile
        self.dt_s = _positive("dt_s", dt_s)
        self.output_dt_s = self.dt_s if output_dt_s is None else _positive("output_dt_s", output_dt_s)
        self.every = int(round(self.output_dt_s / self.dt_s))
        whole = abs(self.every * self.dt_s - self.output_dt_s) <= 1e-9 * self.output_dt_s
        if method == "rk4" and (self.every < 1 or not whole):
            raise GHVInputError(f"output_dt_s = {self.output_dt_s} is not a whole number of steps dt_s = {self.dt_s}")
        self.rtol, self.atol = _positive("rtol", rtol), _positive("atol", atol)
        self.model = model
        self.x0 = model.states.vector(x0, argname="x0")
        uv = model.controls.vector(np.zeros(len(model.controls)) if controls is None else controls, argname="controls")
        self.p = model.default_params if params is None else model.params.vector(params, default=model.default_params)
        start = _time.perf_counter()
        self.loop = ClosedLoop(model, uv, inputs, controllers, actuators, limits, validity)
        self.z0 = self.loop.initial(self.x0, self.p)
        self.loop.build()
        self.G = self.loop.G
        self.step = _rk4_step(self.loop) if method == "rk4" else None
        self.build_s, self.compile_s, self.compiled = _time.perf_counter() - start, 0.0, False
        self._maps = {}
        self._fns = {}

    def _maybe_compile(self, n):
        if self.method != "rk4" or self.compiled or self.compile is False:
            return
        vm_cost_s = self.step.n_instructions() * n * _VM_S_PER_INSTRUCTION
        if self.compile is True or (self.compile == "auto" and vm_cost_s > COMPILE_ABOVE_S):
            from ..core.cache import compile_function
            start = _time.perf_counter()
            step, G = compile_function(self.step, flags=("-O1",)), compile_function(self.G, flags=("-O1",))
            self.compiled = step is not self.step
            self.step, self.G = step, G
            self._maps, self._fns = {}, {}
            self.compile_s += _time.perf_counter() - start

    def run(self, t_final_s, progress=None, x0=None, params=None, controls=None):
        """Simulate ``t_final_s`` seconds from ``x0`` (default: the construction's) -> :class:`Simulation`.

        ``params`` (the model's parameters) and ``controls`` (the base controls the input signals are
        added to) default to the construction's; other values fly the same closed loop (the same
        graph and compiled code; the controllers keep the designs they made at construction) with
        another vehicle or trim: the actuators start at the new base controls."""
        t_final_s = _positive("t_final_s", t_final_s)
        grid_dt = self.dt_s if self.method == "rk4" else self.output_dt_s
        n = int(round(t_final_s / grid_dt))
        if n < 1 or abs(n * grid_dt - t_final_s) > 1e-9 * max(1.0, t_final_s):
            raise GHVInputError(f"t_final_s = {t_final_s} is not a multiple of the step {grid_dt}")
        model, loop = self.model, self.loop
        p = self.p if params is None else model.params.vector(params, default=model.default_params)
        base = loop.base if controls is None else model.controls.vector(controls, argname="controls")
        pv = loop.loop_params(p, base)
        z0 = self.z0.copy()
        if x0 is not None:
            z0[:len(model.states)] = model.states.vector(x0, argname="x0")
        if controls is not None:
            u0 = base + loop.u_ff_at(0.0) - loop.base
            nx = len(model.states)
            for k, a in enumerate(loop.actuators):
                z0[nx + k] = min(max(u0[model.controls.index(a.control)], a.lower), a.upper)
        self._maybe_compile(n)
        start = _time.perf_counter()
        if self.method == "rk4":
            t, Z, outs, reason, steps = _run_rk4(self, z0, pv, n, progress, t_final_s)
        else:
            t, Z, reason, steps = _run_cvodes(self, z0, pv, n, progress, t_final_s)
            outs = None
        ended = False
        finite = np.all(np.isfinite(Z), axis=0)
        if not finite.all():
            last = int(np.argmin(finite))
            if last == 0:
                raise GHVInputError("simulate: the initial state is not finite")
            reason = reason or f"the state became non-finite at t = {t[last]:.4g} s"
            Z, t = Z[:, :last], t[:last]
        N = Z.shape[1]
        if outs is None:
            if N not in self._maps:
                self._maps[N] = self.G.map(N)
            outs = np.vstack([np.asarray(o) for o in self._maps[N](t.reshape(1, -1), Z, np.tile(pv[:, None], (1, N)))])
        sizes = np.cumsum([0] + [self.G.size1_out(i) for i in range(self.G.n_out())])
        Y, U, Uc, R, M = (outs[sizes[i]:sizes[i + 1], :N] for i in range(5))
        if M.size:
            bad = np.where(np.any(M < 0, axis=0) | ~np.all(np.isfinite(M), axis=0))[0]
            if bad.size:
                k = int(bad[0])
                j = int(np.argmin(np.where(np.isfinite(M[:, k]), M[:, k], -np.inf)))
                name = loop.limits[j // 2].name
                Z, t, Y, U, Uc, R = Z[:, :k + 1], t[:k + 1], Y[:, :k + 1], U[:, :k + 1], Uc[:, :k + 1], R[:, :k + 1]
                if k > 0 and np.all(np.isfinite(M[:, k])) and M[j, k - 1] > M[j, k]:
                    # the last sample is the crossing itself, linear between the two samples around it,
                    # so the run ends on the limit (the margin is linear in the signal), not past it
                    theta = float(M[j, k - 1] / (M[j, k - 1] - M[j, k]))
                    for a in (Z, Y, U, Uc, R):
                        a[:, k] = a[:, k - 1] + theta * (a[:, k] - a[:, k - 1])
                    t = t.copy()
                    t[k] = t[k - 1] + theta * (t[k] - t[k - 1])
                val = Z[model.states.index(name), k] if name in model.states else \
                    Y[model.outputs.index(name), k] if name in model.outputs else \
                    R[[r.name for r in loop.reported].index(name), k]
                reason = f"{loop.stop_message(j, float(val))} at t = {t[k]:.4g} s"
                ended = loop.limits[j // 2].why == "end"
        wall = _time.perf_counter() - start
        nx = len(model.states)
        rk4 = self.method == "rk4"
        info = {"method": self.method, "dt_s": self.dt_s if rk4 else None, "output_dt_s": self.output_dt_s,
                "rtol": None if rk4 else self.rtol, "atol": None if rk4 else self.atol,
                "lmm": None if rk4 else self.lmm, "steps": steps, "wall_s": wall, "build_s": self.build_s,
                "compile_s": self.compile_s, "compiled": self.compiled,
                "actuators": [a.as_dict() for a in loop.actuators],
                "controllers": [c.describe() for c in loop.controllers]}
        return Simulation(model, t, Z[:nx].T, U.T, Y.T, Uc.T, Z.T, loop.z_names, R.T.reshape(len(t), -1),
                          list(loop.reported), "completed" if reason is None or ended else "stopped", reason, info)


def _rk4_step(loop):
    """(z_aug, p, h) -> (z_aug_next, outputs at the step's start) with z_aug = [z; t]: one classical
    RK4 step (SX, the closed loop inlined four times); the outputs are ``loop.G``'s, stacked, and
    share their model evaluation with the first stage."""
    nz = loop.F.size1_in(1)
    za, p, h = ca.SX.sym("za", nz + 1), ca.SX.sym("p", loop.F.size1_in(2)), ca.SX.sym("h")
    z, t = za[:nz], za[nz]
    F = loop.F
    k1 = F(t, z, p)
    k2 = F(t + h / 2, z + h / 2 * k1, p)
    k3 = F(t + h / 2, z + h / 2 * k2, p)
    k4 = F(t + h, z + h * k3, p)
    nxt = ca.vertcat(z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h)
    outs = ca.vertcat(*loop.G(t, z, p))
    nxt, outs = ca.cse([nxt, outs])
    return ca.Function("closed_loop_rk4", [za, p, h], [nxt, outs], ["za", "p", "h"], ["za_next", "outputs"])


def _run_rk4(sim, z0, p, n, progress, t_final):
    """RK4 in chunks of whole output samples -> (t, Z, outputs at the samples, reason, steps)."""
    dt, every, step, G = sim.dt_s, sim.every, sim.step, sim.G
    loop = sim.loop
    # whole outputs per chunk (~5 s at 10 ms): a signal is seen after a chunk, so a chunk stays short
    chunk = max(every, min(n, (500 // every) * every or every))
    za = np.append(z0, 0.0)
    samples, times, outputs = [z0[:, None]], [np.array([0.0])], []
    done, reason = 0, None
    fns = sim._fns
    while done < n:
        k = min(chunk, n - done)
        if k not in fns:
            fns[k] = step.mapaccum("rk4_chain", k, [0], [0])
        res = fns[k](za, p, dt)
        check(f"at t = {done * dt:.2f} s of the simulation")
        out, o = np.asarray(res[0]), np.asarray(res[1])
        sel = out[:, every - 1::every]
        samples.append(sel[:-1])
        times.append(sel[-1])
        outputs.append(o[:, ::every])          # the outputs at the start of each sampled step
        za = out[:, -1]
        done += k
        if progress is not None:
            progress(done * dt, t_final)
        if not np.all(np.isfinite(za)) or (loop.limits and np.any(np.asarray(G(za[-1], za[:-1], p)[4]) < 0)):
            break
    outputs.append(np.vstack([np.asarray(v) for v in G(za[-1], za[:-1], p)]))
    Z = np.hstack(samples)
    t = np.concatenate(times)
    t[1:] = np.round(t[1:] / dt) * dt           # the accumulated t, without its rounding drift
    return t, Z, np.hstack(outputs), reason, done


def _run_cvodes(sim, z0, p, n, progress, t_final):
    loop, out_dt, rtol, atol, lmm = sim.loop, sim.output_dt_s, sim.rtol, sim.atol, sim.lmm
    nz = loop.F.size1_in(1)
    z, t, pp = ca.SX.sym("z", nz), ca.SX.sym("t"), ca.SX.sym("p", loop.F.size1_in(2) + 1)
    dae = {"t": t, "x": z, "p": pp, "ode": loop.F(t + pp[-1], z, pp[:-1])}
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 100000, "linear_multistep_method": lmm,
            "nonlinear_solver_iteration": "newton" if lmm == "bdf" else "functional"}
    chunk = min(n, max(1, int(round(10.0 / out_dt))))      # restart (and check events) every ~10 s
    fns = sim._fns
    samples, times = [z0[:, None]], [np.array([0.0])]
    zk, done, reason, stats = np.asarray(z0, float), 0, None, 0
    while done < n:
        k = min(chunk, n - done)
        if k not in fns:
            fns[k] = ca.integrator("closed_loop_cvodes", "cvodes", dae, 0.0, list(out_dt * np.arange(1, k + 1)), opts)
        t0 = done * out_dt
        try:
            res = fns[k](x0=zk, p=np.append(p, t0))
        except RuntimeError as exc:
            check(f"at t = {t0:.2f} s of the simulation")     # a signal, not an integrator failure
            reason = f"the integrator failed after t = {t0:.4g} s ({str(exc).splitlines()[-1][:120]})"
            break
        check(f"at t = {t0:.2f} s of the simulation")
        Xk = np.asarray(res["xf"])
        stats += int(fns[k].stats().get("nsteps", 0) or 0)
        samples.append(Xk)
        times.append(t0 + out_dt * np.arange(1, k + 1))
        zk = Xk[:, -1]
        done += k
        if progress is not None:
            progress(done * out_dt, t_final)
        if not np.all(np.isfinite(zk)):
            break
        if loop.limits:
            M = np.asarray(loop.G(done * out_dt, zk, p)[4]).ravel()
            if np.any(M < 0):
                break
    return np.concatenate(times), np.hstack(samples), reason, stats
