"""Trim as one nonlinear program over all unknowns at once, solved by IPOPT through ``nlpsol``.

A :class:`TrimSpec` says, by signal name, which states and controls are fixed or bounded, which
state derivatives are targeted and which outputs are targeted or bounded (as MATLAB's ``operspec``
does).  The mode helpers (:func:`level`, :func:`climb`, :func:`turn`, :func:`pullup`) fill one in
from the vehicle's own trim templates (``model.vehicle``, :mod:`ghv_casadi.core.vehicle`); any other
combination can be written directly.

The NLP (scaled by the signal table's nominal scales)::

    min_z  J(x, u)     s.t.  xdot_i(x, u) = target_i          (targeted derivatives)
                             y_j(x, u)  = target_j, or lo_j <= y_j <= hi_j   (outputs)
                             lb <= [x; u] <= ub                 (native bounds; fixed: lb = ub)

``J`` picks among redundant controls: ``'min_deflection'`` (sum of squared deflections over 20 deg
of the controls whose role is ``'surface'``) or ``'min_fuel'`` (the ``fuel_flow`` output, or the
throttles, plus 1e-3 of the deflection term).  The solver depends
only on the structure of the spec (which names), so sweeps reuse it with new numbers and warm
starts (:class:`TrimProblem`).
"""
import time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ..core.interrupt import check, in_solver, watch
from ..core.model import Model
from ..core.signals import Record, column
from ..errors import GHVInputError
from ..units import DEG, RAD2DEG

OBJECTIVES = ("min_deflection", "min_fuel")


class TrimError(GHVInputError):
    """No trim exists (or none was found): carries the :class:`TrimResult` with its report."""

    def __init__(self, result):
        self.result = result
        super().__init__("no trim: " + "; ".join(result.reasons))


@dataclass(frozen=True)
class TrimSpec:
    """What a trim must satisfy (all values in the library's units: ft, lbf, s, rad).

    Attributes
    ----------
    mode : str
        A label (``'level'``, ``'climb'``, ``'turn'``, ``'pullup'``, ``'custom'``...).
    fixed : dict
        ``{state or control name: value}``.
    bounds : dict
        ``{state, control or output name: (lower, upper)}``.
    derivatives : dict
        ``{state name: target d(state)/dt}``.
    outputs : dict
        ``{output name: target value}``.
    objective : str
        ``'min_deflection'`` or ``'min_fuel'``.
    guess : dict
        ``{state or control name: initial value}``.
    links : dict
        ``{name: other}``: the state or control ``name`` equals ``other`` (e.g. symmetric elevons).
    condition : dict
        The flight condition asked for (for reports), e.g. ``{'mach': 5, 'altitude_ft': 65000}``.
    bound_notes : dict
        ``{name: why}``: what a bound of ``bounds`` stands for, reported when a trim ends on it.
    """

    mode: str = "custom"
    fixed: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)
    derivatives: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)
    objective: str = "min_deflection"
    guess: dict = field(default_factory=dict)
    links: dict = field(default_factory=dict)
    condition: dict = field(default_factory=dict)
    bound_notes: dict = field(default_factory=dict)

    def structure(self):
        """What the NLP depends on (names, not values)."""
        return (tuple(sorted(self.fixed)), tuple(sorted(self.bounds)), tuple(sorted(self.derivatives)),
                tuple(sorted(self.outputs)), self.objective, tuple(sorted(self.links.items())))


@dataclass(frozen=True)
class TrimResult:
    """A solved (or failed) trim.  Values in library units; ``to_dict`` gives the CLI's JSON."""

    model: Model
    spec: TrimSpec
    success: bool
    solver_status: str
    iterations: int
    solve_wall_s: float
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    xdot: np.ndarray
    y: np.ndarray
    max_residual: float
    active_bounds: tuple
    reasons: tuple
    lam_x: np.ndarray = None
    lam_g: np.ndarray = None
    z: np.ndarray = None

    @property
    def status(self):
        return "trimmed" if self.success else "failed"

    def state(self, name):
        return float(self.x[self.model.states.index(name)])

    def control(self, name):
        return float(self.u[self.model.controls.index(name)])

    def output(self, name):
        return float(self.y[self.model.outputs.index(name)])

    def residuals(self):
        """``{state: d(state)/dt - target}`` for every targeted derivative."""
        return {n: float(self.xdot[self.model.states.index(n)] - t) for n, t in self.spec.derivatives.items()}

    def value(self, name, default=np.nan):
        """An output or state by name (outputs first), ``default`` if the model has neither."""
        m = self.model
        if name in m.outputs:
            return self.output(name)
        if name in m.states:
            return self.state(name)
        return default

    def summary(self):
        """The trim's flight quantities as a :class:`~ghv_casadi.core.signals.Record` in library units
        (NaN where the model lacks one): mach, altitude, velocity (``airspeed``, else ``velocity``),
        dynamic_pressure, alpha, beta, theta (else alpha + gamma), phi, gamma, every control, lift,
        drag, thrust, weight, fuel_flow, load_factor, max_residual, iterations, solve_wall.  The
        files and the command line show it through :func:`ghv_casadi.interface.export.trim_dict`."""
        m = self.model
        velocity = self.value("airspeed") if "airspeed" in m.outputs else self.value("velocity")
        theta = self.value("theta") if "theta" in m.outputs else self.value("alpha") + self.value("gamma")
        values = {"mach": self.value("mach"), "altitude": self.value("altitude"), "velocity": velocity,
                  "dynamic_pressure": self.value("dynamic_pressure"), "alpha": self.value("alpha"),
                  "beta": self.value("beta", 0.0), "theta": theta, "phi": self.value("phi", 0.0),
                  "gamma": self.value("gamma"), **m.controls.as_dict(self.u),
                  **{n: self.value(n) for n in ("lift", "drag", "thrust", "weight", "fuel_flow", "load_factor")},
                  "max_residual": self.max_residual, "iterations": self.iterations, "solve_wall": self.solve_wall_s}
        fixed = {s.name for s in SUMMARY_BEFORE + SUMMARY_AFTER}     # a control named alpha is the alpha column
        return Record(SUMMARY_BEFORE + [s for s in m.controls if s.name not in fixed] + SUMMARY_AFTER, values)


#: the columns of :meth:`TrimResult.summary` before and after the controls
SUMMARY_BEFORE = [column("mach", "-"), column("altitude", "ft"), column("velocity", "ft/s", "airspeed"),
                  column("dynamic_pressure", "lbf/ft^2"), column("alpha", "rad"), column("beta", "rad"),
                  column("theta", "rad", "pitch attitude"), column("phi", "rad"), column("gamma", "rad")]
SUMMARY_AFTER = [column("lift", "lbf"), column("drag", "lbf"), column("thrust", "lbf"), column("weight", "lbf"),
                 column("fuel_flow", "lbf/s"), column("load_factor", "-"), column("max_residual", "-"),
                 column("iterations", "-"), column("solve_wall", "s")]


# ----------------------------------------------------------------------------- mode helpers

def make_spec(model, mode="level", mach=None, altitude_ft=None, weight_lbf=None, gamma_rad=0.0,
              bank_rad=None, turn_rate_rad_s=None, load_factor=None, objective="min_deflection",
              heading_rad=np.pi / 2, latitude_rad=0.0):
    """A :class:`TrimSpec` for one of the vehicle's trim modes (``model.vehicle.trim_modes``).

    Parameters
    ----------
    mode : {'level', 'climb', 'turn', 'pullup'} or another mode the vehicle knows
        Straight and level; straight climb/descent at ``gamma_rad``; steady coordinated level turn
        at ``bank_rad`` or ``turn_rate_rad_s``; wings-level pull-up at ``load_factor`` (the
        instantaneous trim at the bottom of the manoeuvre, gamma = 0).
    mach, altitude_ft : float
        The flight condition.
    weight_lbf : float, optional
        Vehicle weight [lbf] (default: the vehicle's; refused by a model of fixed mass).
    heading_rad, latitude_rad : float
        Spherical rotating-Earth models ('level' and 'climb'): the flight's heading (default east)
        and latitude (default the equator).
    """
    vehicle = model.vehicle
    if objective not in OBJECTIVES:
        raise GHVInputError(f"objective: {objective!r} is not one of {', '.join(OBJECTIVES)}")
    if not vehicle.trim_modes:
        raise GHVInputError(f"{model.name}: the {vehicle.name} model has no trim modes; write a TrimSpec")
    if mode not in vehicle.trim_modes:
        raise GHVInputError(f"mode: {mode!r} is not one of {', '.join(vehicle.trim_modes)} ({model.name})")
    for name, value in (("mach", mach), ("altitude_ft", altitude_ft)):
        if value is None or not np.isfinite(value):
            raise GHVInputError(f"{name}: a finite number is required, got {value!r}")
    for name, value in (("weight_lbf", weight_lbf), ("gamma_rad", gamma_rad), ("bank_rad", bank_rad),
                        ("turn_rate_rad_s", turn_rate_rad_s), ("load_factor", load_factor)):
        if value is not None and not np.isfinite(value):
            raise GHVInputError(f"{name}: must be finite, got {value!r}")
    if mode == "turn" and (bank_rad is None) == (turn_rate_rad_s is None):
        raise GHVInputError("turn: give exactly one of bank (deg) or turn rate (deg/s)")
    if mode == "pullup" and load_factor is None:
        raise GHVInputError("pullup: give the load factor")
    if mode != "climb" and gamma_rad != 0.0:
        raise GHVInputError(f"gamma: only the 'climb' mode takes a flight-path angle (mode is {mode!r})")
    if mode != "turn" and (bank_rad is not None or turn_rate_rad_s is not None):
        raise GHVInputError(f"bank / turn rate: only the 'turn' mode takes them (mode is {mode!r})")
    if mode != "pullup" and load_factor is not None:
        raise GHVInputError(f"load factor: only the 'pullup' mode takes one (mode is {mode!r})")
    speed = mach * vehicle.speed_of_sound(altitude_ft)
    fields = vehicle.trim_template(model, mode, speed, mach, altitude_ft, weight_lbf=weight_lbf, gamma_rad=gamma_rad,
                                   bank_rad=bank_rad, turn_rate_rad_s=turn_rate_rad_s, load_factor=load_factor,
                                   heading_rad=heading_rad, latitude_rad=latitude_rad)
    return TrimSpec(mode, objective=objective, **fields)


def level(model, mach, altitude_ft, **kw):
    """Straight and level flight (see :func:`make_spec`)."""
    return make_spec(model, "level", mach, altitude_ft, **kw)


def climb(model, mach, altitude_ft, gamma_rad, **kw):
    """Straight climb (gamma > 0) or descent (see :func:`make_spec`)."""
    return make_spec(model, "climb", mach, altitude_ft, gamma_rad=gamma_rad, **kw)


def turn(model, mach, altitude_ft, bank_rad=None, turn_rate_rad_s=None, **kw):
    """Steady coordinated level turn (see :func:`make_spec`)."""
    return make_spec(model, "turn", mach, altitude_ft, bank_rad=bank_rad, turn_rate_rad_s=turn_rate_rad_s, **kw)


def pullup(model, mach, altitude_ft, load_factor, **kw):
    """Wings-level pull-up at a load factor (see :func:`make_spec`)."""
    return make_spec(model, "pullup", mach, altitude_ft, load_factor=load_factor, **kw)


# ----------------------------------------------------------------------------- the NLP

class TrimProblem:
    """The trim NLP of one spec structure for one model; :meth:`solve` takes the numbers.

    Parameters
    ----------
    model : Model
    spec : TrimSpec
        Only its structure (names) is used here.
    ipopt_options : dict, optional
        Extra IPOPT options.
    """

    def __init__(self, model, spec, ipopt_options=None):
        self.model, self.structure = model, spec.structure()
        self._check_names(model, spec)
        nx, nu = len(model.states), len(model.controls)
        self.sx, self.su = model.states.scales, model.controls.scales
        z = ca.SX.sym("z", nx + nu)
        p = ca.SX.sym("p", len(model.params))
        x = z[:nx] * self.sx
        u = z[nx:] * self.su
        xdot, y = model.f(x, u, p)
        self.deriv_idx = [model.states.index(n) for n in sorted(spec.derivatives)]
        out_names = sorted(set(spec.outputs) | {n for n in spec.bounds if n in model.outputs})
        self.out_names = out_names
        self.out_idx = [model.outputs.index(n) for n in out_names]
        self.sy = model.outputs.scales[self.out_idx]
        allnames = model.states.names + model.controls.names
        self.links = [(allnames.index(a), allnames.index(b)) for a, b in sorted(spec.links.items())]
        link_g = [z[i] - z[j] for i, j in self.links]
        g = ca.vertcat(xdot[self.deriv_idx] / self.sx[self.deriv_idx], y[self.out_idx] / self.sy, *link_g)
        f = self._objective(model, spec.objective, u, y)
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
                "ipopt.constr_viol_tol": 1e-9, "ipopt.max_iter": 150, "ipopt.mu_strategy": "adaptive"}
        opts.update({f"ipopt.{k}": v for k, v in (ipopt_options or {}).items()})
        self.solver = ca.nlpsol("trim", "ipopt", {"x": z, "p": p, "f": f, "g": g}, opts)
        self.evaluate = ca.Function("trim_eval", [z, p], [xdot, y])

    @staticmethod
    def _check_names(model, spec):
        for name in list(spec.fixed) + list(spec.guess):
            if name not in model.states and name not in model.controls:
                raise GHVInputError(f"trim spec: {name!r} is not a state or control of {model.name}")
        for name in spec.bounds:
            if name not in model.states and name not in model.controls and name not in model.outputs:
                raise GHVInputError(f"trim spec bounds: {name!r} is not a state, control or output of {model.name}")
        for name in spec.derivatives:
            model.states.index(name)
        for a, b in spec.links.items():
            for name in (a, b):
                if name not in model.states and name not in model.controls:
                    raise GHVInputError(f"trim spec links: {name!r} is not a state or control of {model.name}")
        for name in spec.outputs:
            model.outputs.index(name)
        if spec.objective not in OBJECTIVES:
            raise GHVInputError(f"objective: {spec.objective!r} is not one of {', '.join(OBJECTIVES)}")

    @staticmethod
    def _objective(model, objective, u, y):
        surfaces = [model.controls.index(s.name) for s in model.controls.with_role("surface")]
        deflection = sum((u[i] / (20 * DEG)) ** 2 for i in surfaces) if surfaces else 0.0
        if objective == "min_deflection":
            return deflection
        if "fuel_flow" in model.outputs:
            fuel = y[model.outputs.index("fuel_flow")] / model.outputs["fuel_flow"].scale
        else:
            fuel = sum(u[model.controls.index(s.name)] for s in model.controls.with_role("throttle"))
        return fuel + 1e-3 * deflection

    def bounds(self, spec):
        """(lbx, ubx, lbg, ubg) in scaled units for the numbers of ``spec``."""
        m = self.model
        lb = np.concatenate([m.states.lower, m.controls.lower])
        ub = np.concatenate([m.states.upper, m.controls.upper])
        names = m.states.names + m.controls.names
        for name, (lo, hi) in spec.bounds.items():
            if name in names:
                i = names.index(name)
                lb[i], ub[i] = max(lb[i], lo), min(ub[i], hi)
        for name, value in spec.fixed.items():
            i = names.index(name)
            if not lb[i] <= value <= ub[i]:
                raise GHVInputError(f"{name} = {value:g} {self._unit(name)} is outside its valid range "
                                    f"[{lb[i]:g}, {ub[i]:g}]")
            lb[i] = ub[i] = value
        scale = np.concatenate([self.sx, self.su])
        lbg = np.concatenate([[spec.derivatives[m.states.names[i]] for i in self.deriv_idx],
                              np.full(len(self.out_idx), -np.inf)])
        ubg = lbg.copy()
        for k, name in enumerate(self.out_names):
            j = len(self.deriv_idx) + k
            lo, hi = spec.bounds.get(name, (-np.inf, np.inf))
            if name in spec.outputs:
                lo = hi = spec.outputs[name]
            lbg[j], ubg[j] = lo, hi
        gscale = np.concatenate([self.sx[self.deriv_idx], self.sy])
        zeros = np.zeros(len(self.links))
        return lb / scale, ub / scale, np.concatenate([lbg / gscale, zeros]), np.concatenate([ubg / gscale, zeros])

    def _unit(self, name):
        m = self.model
        return (m.states[name] if name in m.states else m.controls[name]).unit

    def initial_guess(self, spec, warm=None):
        """Scaled initial point: ``warm`` (an earlier TrimResult) or the spec's guess."""
        m = self.model
        if warm is not None:
            return warm.z.copy()
        x = np.zeros(len(m.states))
        u = np.zeros(len(m.controls))
        for name, v in {**spec.guess, **spec.fixed}.items():
            if name in m.states:
                x[m.states.index(name)] = v
            else:
                u[m.controls.index(name)] = v
        return np.concatenate([x / self.sx, u / self.su])

    def solve(self, spec, warm=None, params=None, raise_on_failure=True):
        """Solve the trim for the numbers in ``spec``.

        Parameters
        ----------
        warm : TrimResult, optional
            Start from this solution (primal and dual): a warm start.
        raise_on_failure : bool
            Raise :class:`TrimError` (default) or return the failed result.
        """
        if spec.structure() != self.structure:
            raise GHVInputError("this TrimProblem was built for a different spec structure")
        m = self.model
        pv = m.default_params if params is None else m.params.vector(params, default=m.default_params)
        lbx, ubx, lbg, ubg = self.bounds(spec)
        z0 = np.clip(self.initial_guess(spec, warm), lbx, ubx)
        args = {"x0": z0, "p": pv, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if warm is not None and warm.lam_x is not None:
            args.update(lam_x0=warm.lam_x, lam_g0=warm.lam_g)
        t0 = time.perf_counter()
        with watch(), in_solver():        # a signal waits for the solve (at most 150 iterations, ms each)
            sol = self.solver(**args)
        check("during a trim")
        wall = time.perf_counter() - t0
        stats = self.solver.stats()
        z = np.asarray(sol["x"]).ravel()
        g = np.asarray(sol["g"]).ravel()
        viol = np.maximum(np.maximum(lbg - g, g - ubg), 0.0)
        max_res = float(viol.max()) if viol.size else 0.0
        xdot, y = (np.asarray(v).ravel() for v in self.evaluate(z, pv))
        nx = len(m.states)
        x, u = z[:nx] * self.sx, z[nx:] * self.su
        ok = bool(stats["success"]) and max_res < 1e-6
        active = self._active(z, lbx, ubx, g, lbg, ubg)
        result = TrimResult(m, spec, ok, stats["return_status"], int(stats["iter_count"]), wall, x, u, pv, xdot, y,
                            max_res, tuple(active), (), np.asarray(sol["lam_x"]).ravel(),
                            np.asarray(sol["lam_g"]).ravel(), z)
        if not ok:
            result = replace(result, reasons=tuple(diagnose(result)))
            if raise_on_failure:
                raise TrimError(result)
        return result

    def _active(self, z, lbx, ubx, g, lbg, ubg):
        m = self.model
        names = m.states.names + m.controls.names
        out = []
        for i, name in enumerate(names):
            if lbx[i] == ubx[i] or name in ("q0", "q1", "q2", "q3"):   # |q| <= 1 is no physical limit
                continue
            if np.isfinite(lbx[i]) and z[i] - lbx[i] <= 1e-6 * max(1.0, abs(lbx[i])):
                out.append(f"{name} at lower bound")
            elif np.isfinite(ubx[i]) and ubx[i] - z[i] <= 1e-6 * max(1.0, abs(ubx[i])):
                out.append(f"{name} at upper bound")
        k0 = len(self.deriv_idx)
        for k, name in enumerate(self.out_names):
            j = k0 + k
            if lbg[j] == ubg[j]:
                continue
            if np.isfinite(lbg[j]) and g[j] - lbg[j] <= 1e-6 * max(1.0, abs(lbg[j])):
                out.append(f"{name} at lower bound")
            elif np.isfinite(ubg[j]) and ubg[j] - g[j] <= 1e-6 * max(1.0, abs(ubg[j])):
                out.append(f"{name} at upper bound")
        return out


def diagnose(result):
    """What prevents trim, read off the last iterate: a saturated throttle (thrust) or surface, a
    bound of the spec that holds (e.g. the alpha range of the data), the vehicle's corridor."""
    m, spec, reasons = result.model, result.spec, []
    active = set(result.active_bounds)

    def at(name):
        return f"{name} at upper bound" in active or f"{name} at lower bound" in active

    for s in m.controls.with_role("throttle"):
        if f"{s.name} at upper bound" in active:
            reasons.append(f"thrust: {s.name} at its upper bound {s.upper:g}; the engine cannot balance the drag here")
        elif f"{s.name} at lower bound" in active:
            reasons.append(f"thrust: {s.name} at {s.lower:g} and thrust still exceeds drag")
    for s in m.controls.with_role("surface"):
        if at(s.name):
            reasons.append(f"surface: {s.name} at its {s.upper * RAD2DEG:g} deg limit; the moments cannot be trimmed")
    for name, (lo, hi) in spec.bounds.items():
        value = result.value(name)
        table = m.states if name in m.states else m.controls if name in m.controls else m.outputs
        angle = table[name].unit == "rad"
        near = angle and np.isfinite(value) and min(abs(value - lo), abs(value - hi)) < 0.5 * DEG
        if at(name) or near:
            f, unit = (RAD2DEG, " deg") if angle else (1.0, f" {table[name].unit}")
            note = spec.bound_notes.get(name, "of the trim spec")
            reasons.append(f"{name}: at the {lo * f:g}..{hi * f:g}{unit} limit {note}")
    corridor = m.vehicle.corridor_psf
    if corridor and "dynamic_pressure" in m.outputs:
        q = result.output("dynamic_pressure")
        if not corridor[0] <= q <= corridor[1]:
            reasons.append(f"corridor: dynamic pressure {q:.0f} psf is outside the {corridor[0]:g}-"
                           f"{corridor[1]:g} psf corridor")
    if not reasons or all(r.startswith("corridor:") for r in reasons):
        reasons.append(f"the trim equations have no solution within the bounds (IPOPT: {result.solver_status}, "
                       f"max residual {result.max_residual:.3g})")
    return reasons


def solve_trim(model, spec, warm=None, raise_on_failure=True, params=None, **kw):
    """Solve ``spec`` on ``model`` (``params``: the model parameters, default the model's), reusing the
    NLP of an earlier call with the same structure (kept on the model, so it lives exactly as long as
    the model)."""
    cache = model.cached("trim_problems", dict)
    key = (spec.structure(), tuple(sorted(kw.get("ipopt_options", {}).items())))
    if key not in cache:
        cache[key] = TrimProblem(model, spec, **kw)
    return cache[key].solve(spec, warm=warm, params=params, raise_on_failure=raise_on_failure)
