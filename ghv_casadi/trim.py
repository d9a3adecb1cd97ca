"""Trim as one nonlinear program over all unknowns at once, solved by IPOPT through ``nlpsol``.

A :class:`TrimSpec` says, by signal name, which states and controls are fixed or bounded, which
state derivatives are targeted and which outputs are targeted or bounded (as MATLAB's ``operspec``
does).  The mode helpers (:func:`level`, :func:`climb`, :func:`turn`, :func:`pullup`) fill one in
for the built-in vehicles; any other combination can be written directly.

The NLP (scaled by the signal table's nominal scales)::

    min_z  J(x, u)     s.t.  xdot_i(x, u) = target_i          (targeted derivatives)
                             y_j(x, u)  = target_j, or lo_j <= y_j <= hi_j   (outputs)
                             lb <= [x; u] <= ub                 (native bounds; fixed: lb = ub)

``J`` picks among redundant controls: ``'min_deflection'`` (sum of squared surface deflections
over 20 deg) or ``'min_fuel'`` (fuel flow, plus 1e-3 of the deflection term).  The solver depends
only on the structure of the spec (which names), so sweeps reuse it with new numbers and warm
starts (:class:`TrimProblem`).
"""
import time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from .errors import GHVInputError
from .units import DEG, RAD2DEG

#: The dynamic-pressure corridor of the seeds (AIAA 2006-8087), lbf/ft^2.
CORRIDOR_PSF = (500.0, 2260.0)
MODES = ("level", "climb", "turn", "pullup", "custom")
OBJECTIVES = ("min_deflection", "min_fuel")
ALPHA_LIMITS_RAD = (-1.0 * DEG, 12.0 * DEG)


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
        A label (``'level'``, ``'climb'``, ``'turn'``, ``'pullup'`` or ``'custom'``).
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

    def structure(self):
        """What the NLP depends on (names, not values)."""
        return (tuple(sorted(self.fixed)), tuple(sorted(self.bounds)), tuple(sorted(self.derivatives)),
                tuple(sorted(self.outputs)), self.objective, tuple(sorted(self.links.items())))


@dataclass(frozen=True)
class TrimResult:
    """A solved (or failed) trim.  Values in library units; ``to_dict`` gives the CLI's JSON."""

    model: object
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

    def _get(self, name, default=np.nan):
        m = self.model
        if name in m.outputs:
            return self.output(name)
        if name in m.states:
            return self.state(name)
        return default

    def to_dict(self):
        """The machine-readable result (angles in deg, names with units)."""
        m = self.model
        velocity = self._get("airspeed") if "airspeed" in m.outputs else self._get("velocity")
        theta = self._get("theta") if "theta" in m.outputs else self._get("alpha") + self._get("gamma")
        weight = self._get("weight")
        if not np.isfinite(weight) and "mass_slug" in m.info:
            weight = m.info["mass_slug"] * m.info["g_ft_s2"]
        out = {
            "status": self.status, "mode": self.spec.mode, "vehicle": m.info.get("vehicle", m.name),
            "mach": self._get("mach"), "altitude_ft": self._get("altitude"), "velocity_ft_s": velocity,
            "dynamic_pressure_psf": self._get("dynamic_pressure"), "alpha_deg": self._get("alpha") * RAD2DEG,
            "beta_deg": self._get("beta", 0.0) * RAD2DEG, "theta_deg": theta * RAD2DEG,
            "phi_deg": self._get("phi", 0.0) * RAD2DEG, "gamma_deg": self._get("gamma") * RAD2DEG,
        }
        for s, v in zip(m.controls, self.u):
            out[f"{s.name}_deg" if s.unit == "rad" else s.name] = float(v * RAD2DEG if s.unit == "rad" else v)
        thrust = self._get("thrust_out") if "thrust_out" in m.outputs else self._get("thrust")
        out.update({"lift_lbf": self._get("lift"), "drag_lbf": self._get("drag"), "thrust_lbf": thrust,
                    "weight_lbf": weight, "fuel_flow_lbf_s": self._get("fuel_flow"),
                    "load_factor": self._get("load_factor"),
                    "max_residual": self.max_residual, "solver_status": self.solver_status,
                    "iterations": self.iterations, "solve_wall_s": self.solve_wall_s,
                    "active_bounds": list(self.active_bounds), "reasons": list(self.reasons),
                    "in_corridor": bool(CORRIDOR_PSF[0] <= self._get("dynamic_pressure") <= CORRIDOR_PSF[1]),
                    "condition": self.spec.condition, "objective": self.spec.objective,
                    "states": m.states.as_dict(self.x), "controls": m.controls.as_dict(self.u),
                    "derivative_residuals": self.residuals(), "options": m.info})
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}

    def report(self):
        """A text table of the trim with units."""
        d = self.to_dict()
        m = self.model
        lines = [f"{d['vehicle']} trim ({d['mode']}): {d['status'].upper()}  [{self.solver_status}, "
                 f"{self.iterations} iterations, {1e3 * self.solve_wall_s:.1f} ms]"]
        rows = [("Mach", d["mach"], "-"), ("altitude", d["altitude_ft"], "ft"), ("velocity", d["velocity_ft_s"], "ft/s"),
                ("dynamic pressure", d["dynamic_pressure_psf"], "lbf/ft^2"), ("alpha", d["alpha_deg"], "deg"),
                ("beta", d["beta_deg"], "deg"), ("theta", d["theta_deg"], "deg"), ("phi", d["phi_deg"], "deg"),
                ("gamma", d["gamma_deg"], "deg")]
        rows += [(s.name.replace("_", " "), d[f"{s.name}_deg" if s.unit == "rad" else s.name],
                  "deg" if s.unit == "rad" else s.unit) for s in m.controls]
        rows += [("lift", d["lift_lbf"], "lbf"), ("drag", d["drag_lbf"], "lbf"), ("thrust", d["thrust_lbf"], "lbf"),
                 ("weight", d["weight_lbf"], "lbf"), ("fuel flow", d["fuel_flow_lbf_s"], "lbf/s"),
                 ("load factor", d["load_factor"], "-"), ("max residual", d["max_residual"], "(scaled)")]
        for label, v, unit in rows:
            if v is not None:
                lines.append(f"  {label:<18} {v:>14.6g}  {unit}")
        if not d["in_corridor"] and d["dynamic_pressure_psf"] is not None:
            lines.append(f"  note: dynamic pressure outside the {CORRIDOR_PSF[0]:g}-{CORRIDOR_PSF[1]:g} psf corridor")
        if self.active_bounds:
            lines.append("  active bounds: " + ", ".join(self.active_bounds))
        for r in self.reasons:
            lines.append(f"  why: {r}")
        if "control_residuals" in m.info:
            lines.append(f"  aero: {m.info['aero_model']}, control_residuals={m.info['control_residuals']}")
        return "\n".join(lines)


# ----------------------------------------------------------------------------- mode helpers

def _vehicle(model):
    v = model.info.get("vehicle")
    if v == "ghv" and model.info.get("eom") not in ("flat_6dof", "spherical_6dof"):
        raise GHVInputError(f"trim modes need a 6-DOF GHV (got {model.info.get('eom')}); "
                            "write a custom TrimSpec for other models")
    if v not in ("ghv", "wang-stengel"):
        raise GHVInputError(f"trim modes know the 'ghv' and 'wang-stengel' vehicles, not {v!r}")
    return v


def _speed_of_sound(model, altitude_ft):
    if "speed_of_sound" in model.outputs:
        x = model.state({"altitude": altitude_ft, "u": 1000.0, "q0": 1.0, "weight": 250000.0})
        return model(x, model.control({"throttle": 0.5}))[1][model.outputs.index("speed_of_sound")]
    x = model.state({"altitude": altitude_ft, "velocity": 1000.0})
    return 1000.0 / model(x, model.control())[1][model.outputs.index("mach")]


def make_spec(model, mode="level", mach=None, altitude_ft=None, weight_lbf=250000.0, gamma_rad=0.0,
              bank_rad=None, turn_rate_rad_s=None, load_factor=None, objective="min_deflection",
              heading_rad=np.pi / 2, latitude_rad=0.0):
    """A :class:`TrimSpec` for one of the standard modes.

    Parameters
    ----------
    mode : {'level', 'climb', 'turn', 'pullup'}
        Straight and level; straight climb/descent at ``gamma_rad``; steady coordinated level turn
        at ``bank_rad`` or ``turn_rate_rad_s``; wings-level pull-up at ``load_factor`` (the
        instantaneous trim at the bottom of the manoeuvre, gamma = 0).
    mach, altitude_ft : float
        The flight condition.
    weight_lbf : float
        Vehicle weight (GHV; the Wang-Stengel model has a fixed mass).
    heading_rad, latitude_rad : float
        Spherical rotating-Earth 6-DOF only ('level' and 'climb'): the flight's heading (default
        east) and latitude (default the equator).  The trim is steady relative to the local NED
        frame: the body turns with the Earth and follows the curvature (Euler-angle rates zero),
        so the lift needed includes the centrifugal relief (V^2/r ~ g/3 at Mach 15) and the
        Coriolis term.
    """
    if mode not in MODES[:-1]:
        raise GHVInputError(f"mode: {mode!r} is not one of {', '.join(MODES[:-1])}")
    if objective not in OBJECTIVES:
        raise GHVInputError(f"objective: {objective!r} is not one of {', '.join(OBJECTIVES)}")
    if mach is None or altitude_ft is None:
        raise GHVInputError("mach and altitude_ft are required")
    if mode == "turn" and (bank_rad is None) == (turn_rate_rad_s is None):
        raise GHVInputError("turn: give exactly one of bank (deg) or turn rate (deg/s)")
    if mode == "pullup" and load_factor is None:
        raise GHVInputError("pullup: give the load factor")
    if mode != "climb" and gamma_rad != 0.0:
        raise GHVInputError(f"gamma: only the 'climb' mode takes a flight-path angle (mode is {mode!r})")
    vehicle = _vehicle(model)
    a = _speed_of_sound(model, altitude_ft)
    V = mach * a
    cond = {"mach": mach, "altitude_ft": altitude_ft, "mode": mode}
    if vehicle == "wang-stengel":
        if mode in ("turn", "pullup"):
            raise GHVInputError(f"mode {mode!r} needs a 6-DOF model; the Wang-Stengel model is longitudinal")
        cond["gamma_deg"] = gamma_rad * RAD2DEG
        return TrimSpec(mode, fixed={"altitude": altitude_ft, "gamma": gamma_rad, "q": 0.0, "throttle_rate": 0.0},
                        bounds={"alpha": ALPHA_LIMITS_RAD},
                        derivatives={"velocity": 0.0, "gamma": 0.0, "q": 0.0, "throttle_rate": 0.0},
                        outputs={"mach": mach}, objective=objective,
                        guess={"velocity": V, "alpha": 0.03, "throttle": 0.2, "throttle_command": 0.2,
                               "elevator": -0.005}, condition=cond)
    from .frames import quaternion_from_euler
    cond["weight_lbf"] = weight_lbf
    if model.info.get("eom") == "spherical_6dof":
        return _spherical_spec(model, mode, V, altitude_ft, weight_lbf, gamma_rad, heading_rad, latitude_rad,
                               objective, cond)
    alpha0 = 2.0 * DEG
    phi0 = 0.0
    fixed = {"north": 0.0, "east": 0.0, "altitude": altitude_ft, "weight": weight_lbf}
    outputs = {"mach": mach, "beta": 0.0, "psi": 0.0, "quaternion_norm": 1.0}
    derivs = {n: 0.0 for n in ("u", "v", "w", "p", "q", "r")}
    links = {}
    if "thrust" in model.states:
        derivs["thrust"] = 0.0
    if mode in ("level", "climb", "pullup"):
        # wings-level symmetric flight: the lateral variables are exactly zero and the elevons move
        # together, so the lateral equations hold exactly (by the model's symmetry) and the linear
        # model decouples with exact zeros
        fixed.update({"v": 0.0, "q1": 0.0, "q3": 0.0, "p": 0.0, "r": 0.0, "rudder": 0.0})
        links = {"left_elevon": "right_elevon"}
        outputs = {"mach": mach, "quaternion_norm": 1.0}
        derivs = {n: 0.0 for n in ("u", "w", "q")}
        if "thrust" in model.states:
            derivs["thrust"] = 0.0
    if mode in ("level", "climb"):
        fixed["q"] = 0.0
        outputs["gamma"] = gamma_rad
        cond["gamma_deg"] = gamma_rad * RAD2DEG
    elif mode == "turn":
        outputs.update({"gamma": 0.0, "phi_dot": 0.0, "theta_dot": 0.0})
        if bank_rad is not None:
            outputs["phi"] = bank_rad
            phi0 = bank_rad
            cond["bank_deg"] = bank_rad * RAD2DEG
        else:
            outputs["psi_dot"] = turn_rate_rad_s
            phi0 = np.arctan(V * turn_rate_rad_s / 32.174)
            cond["turn_rate_deg_s"] = turn_rate_rad_s * RAD2DEG
        del outputs["psi"]   # the heading turns
    else:  # pull-up
        outputs.update({"gamma": 0.0, "load_factor": load_factor})
        cond["load_factor"] = load_factor
    theta0 = alpha0 + gamma_rad
    q = np.asarray(quaternion_from_euler(phi0, theta0, 0.0)).ravel()
    guess = {"u": V * np.cos(alpha0), "w": V * np.sin(alpha0), "q0": q[0], "q1": q[1], "q2": q[2], "q3": q[3],
             "throttle": 0.5, "right_elevon": -5 * DEG, "left_elevon": -5 * DEG}
    return TrimSpec(mode, fixed=fixed, bounds={"alpha": ALPHA_LIMITS_RAD}, derivatives=derivs, outputs=outputs,
                    objective=objective, guess=guess, links=links, condition=cond)


def _spherical_spec(model, mode, V, altitude_ft, weight_lbf, gamma_rad, heading_rad, latitude_rad, objective, cond):
    from .frames import quaternion_from_euler
    if mode not in ("level", "climb"):
        raise GHVInputError(f"mode {mode!r}: the spherical-Earth trim does 'level' and 'climb' only")
    cond.update({"gamma_deg": gamma_rad * RAD2DEG, "heading_deg": heading_rad * RAD2DEG,
                 "latitude_deg": latitude_rad * RAD2DEG, "earth": "spherical, rotating"})
    fixed = {"latitude": latitude_rad, "longitude": 0.0, "altitude": altitude_ft, "weight": weight_lbf}
    derivs = {n: 0.0 for n in ("u", "v", "w", "p", "q", "r")}
    if "thrust" in model.states:
        derivs["thrust"] = 0.0
    outputs = {"mach": cond["mach"], "gamma": gamma_rad, "beta": 0.0, "psi": heading_rad, "quaternion_norm": 1.0,
               "phi_dot": 0.0, "theta_dot": 0.0, "psi_dot": 0.0}
    alpha0 = 2.0 * DEG
    q = np.asarray(quaternion_from_euler(0.0, alpha0 + gamma_rad, heading_rad)).ravel()
    guess = {"u": V * np.cos(alpha0), "w": V * np.sin(alpha0), "q0": q[0], "q1": q[1], "q2": q[2], "q3": q[3],
             "throttle": 0.5, "right_elevon": -5 * DEG, "left_elevon": -5 * DEG}
    return TrimSpec(mode, fixed=fixed, bounds={"alpha": ALPHA_LIMITS_RAD}, derivatives=derivs, outputs=outputs,
                    objective=objective, guess=guess, condition=cond)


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
        surfaces = [i for i, s in enumerate(model.controls) if s.unit == "rad"]
        deflection = sum((u[i] / (20 * DEG)) ** 2 for i in surfaces) if surfaces else 0.0
        if objective == "min_deflection":
            return deflection
        if "fuel_flow" in model.outputs:
            fuel = y[model.outputs.index("fuel_flow")] / model.outputs["fuel_flow"].scale
        else:
            fuel = sum(u[i] for i, s in enumerate(model.controls) if s.name.startswith("throttle"))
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
        sol = self.solver(**args)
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
    """What prevents trim, read off the last iterate (thrust, elevon, alpha, corridor)."""
    m, reasons = result.model, []
    active = " | ".join(result.active_bounds)
    for name in m.controls.names:
        if name.startswith("throttle"):
            if f"{name} at upper bound" in active:
                reasons.append(f"thrust: {name} at its upper bound {m.controls[name].upper:g}; the engine "
                               "cannot balance the drag here")
            elif f"{name} at lower bound" in active:
                reasons.append(f"thrust: {name} at 0 and thrust still exceeds drag")
    for s in m.controls:
        if s.unit == "rad" and (f"{s.name} at upper bound" in active or f"{s.name} at lower bound" in active):
            reasons.append(f"{'elevon' if 'elev' in s.name else s.name}: {s.name} at its "
                           f"{s.upper * RAD2DEG:g} deg limit; the pitching moment cannot be trimmed")
    alpha = result._get("alpha")
    near = np.isfinite(alpha) and min(abs(alpha - ALPHA_LIMITS_RAD[0]), abs(alpha - ALPHA_LIMITS_RAD[1])) < 0.5 * DEG
    if "alpha at upper bound" in active or "alpha at lower bound" in active or near:
        reasons.append(f"alpha: at the {ALPHA_LIMITS_RAD[0] * RAD2DEG:g}..{ALPHA_LIMITS_RAD[1] * RAD2DEG:g} deg "
                       "limit of the aerodynamic data; lift cannot balance the weight")
    if "dynamic_pressure" in m.outputs:
        q = result.output("dynamic_pressure")
        if not CORRIDOR_PSF[0] <= q <= CORRIDOR_PSF[1]:
            reasons.append(f"corridor: dynamic pressure {q:.0f} psf is outside the {CORRIDOR_PSF[0]:g}-"
                           f"{CORRIDOR_PSF[1]:g} psf corridor")
    if not reasons or all(r.startswith("corridor:") for r in reasons):
        reasons.append(f"the trim equations have no solution within the bounds (IPOPT: {result.solver_status}, "
                       f"max residual {result.max_residual:.3g})")
    return reasons


def solve_trim(model, spec, warm=None, raise_on_failure=True, **kw):
    """Solve ``spec`` on ``model``, reusing the NLP of an earlier call with the same structure (kept on
    the model, so it lives exactly as long as the model)."""
    cache = model.__dict__.setdefault("_trim_problems", {})
    key = (spec.structure(), tuple(sorted(kw.get("ipopt_options", {}).items())))
    if key not in cache:
        cache[key] = TrimProblem(model, spec, **kw)
    return cache[key].solve(spec, warm=warm, raise_on_failure=raise_on_failure)
