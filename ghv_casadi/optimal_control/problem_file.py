"""TOML problem files (the ``ocp/`` folder), read into a :class:`~.problem.Problem`.

Schema (every dimensioned value carries its unit; angles may be given in ``deg``)::

    [problem]
    name = "shuttle_reentry"            # required
    description = "..."
    model = "shuttle"                    # shuttle | ghv_point_mass | ghv_point_mass_glide
    transcription = "hermite_simpson"    # trapezoidal | hermite_simpson | radau
    intervals = 100
    degree = 3                           # radau only
    mesh_tolerance = 1e-6                # optional: refine the mesh to this scaled error
    relax_first = ["Cm_cg"]              # optional: solve first without these path constraints, then
                                         # the full problem from that solution (ghv_casadi.optimal_control.driver)
    corridor_psf = [500, 2260]           # optional: dynamic-pressure lines drawn on the plots
    propulsion = { turbojet_to_ramjet_mach = [1.1, 1.5] }   # optional: PropulsionOptions of the GHV
                                         # engine (mode windows [start, end]; rocket_isp_s = {value, unit})

    [objective]
    maximize = "latitude"                # a state at the final time; or minimize = "...",
    # integral = "fuel_flow"             # with sense = "min" | "max": an output integrated over time
    # minimize = "final_time"

    [time]
    initial = { value = 0, unit = "s" }
    final = { lower = 500, upper = 4000, guess = 2000, unit = "s" }

    [initial]                            # boundary conditions: value (fixed) or lower/upper (bounded),
    altitude = { value = 260000, unit = "ft" }   # on states or on outputs (e.g. mach = { value = 3 })
    [final]
    gamma = { value = -5, unit = "deg" }
    [bounds]                             # over the whole trajectory, states or controls
    alpha = { lower = -90, upper = 90, unit = "deg" }
    [path]                               # on named outputs at every collocation point
    heating_rate = { upper = 70, unit = "BTU/(ft^2 s)" }
    [guess]                              # initial/final state values and control values (or [start, end])
    final = { longitude = { value = 75, unit = "deg" } }
    controls = { alpha = { value = 17.4, unit = "deg" }, bank = { value = [-75, 0], unit = "deg" } }

    [parameters]                         # model parameters (default: the model's), e.g. a c.g. shift
    xcg_offset = { value = -4, unit = "ft" }

    [[phase]]                            # optional: several phases; each may hold the tables above
    name = "turbojet"                    # (time, initial, final, bounds, path, guess, parameters,
                                         #  model, transcription, intervals, degree)

An unknown key, a missing or unknown unit, a bound with lower > upper, or a name the model does not
have raises :class:`ProblemFileError` naming the file, the key and the reason.
"""
import tomllib
from pathlib import Path

import numpy as np

from ..errors import GHVInputError
from ..units import DEG, FT_PER_M
from .problem import TRANSCRIPTIONS, Objective, Phase, Problem


class ProblemFileError(GHVInputError):
    def __init__(self, path, key, reason):
        self.path, self.key, self.reason = str(path), key, reason
        super().__init__(f"{path}: key '{key}': {reason}")


#: accepted units for each library unit, with the factor to the library unit
UNITS = {
    "ft": {"ft": 1.0, "m": FT_PER_M, "km": 1000 * FT_PER_M, "kft": 1000.0},
    "rad": {"rad": 1.0, "deg": DEG},
    "ft/s": {"ft/s": 1.0, "m/s": FT_PER_M},
    "lbf/ft^2": {"lbf/ft^2": 1.0, "psf": 1.0},
    "lbf": {"lbf": 1.0},
    "lbf/s": {"lbf/s": 1.0},
    "s": {"s": 1.0},
    "-": {"-": 1.0, "": 1.0},
    "BTU/(ft^2 s)": {"BTU/(ft^2 s)": 1.0},
    "slug/ft^3": {"slug/ft^3": 1.0},
}
MODELS = ("shuttle", "ghv_point_mass", "ghv_point_mass_glide")
SECTION_KEYS = {"problem", "objective", "time", "initial", "final", "bounds", "path", "guess", "parameters", "phase",
                "ipopt"}
PHASE_SECTIONS = ("time", "initial", "final", "bounds", "path", "guess", "parameters")
PHASE_KEYS = {"name", "model", "transcription", "intervals", "degree", *PHASE_SECTIONS}
PROBLEM_KEYS = {"name", "description", "model", "transcription", "intervals", "degree", "mesh_tolerance",
                "corridor_psf", "relax_first", "propulsion"}


PROPULSION_KEYS = {"turbojet_to_ramjet_mach", "ramjet_to_rocket_mach", "rocket_isp_s"}


def build_model(name, path="<problem>", propulsion=None):
    """The model a problem file names (see :data:`MODELS`); ``propulsion``: ``PropulsionOptions`` fields."""
    if name == "shuttle":
        if propulsion:
            raise ProblemFileError(path, "problem.propulsion", "the shuttle model has no engine")
        from ..vehicles.shuttle import build
        return build()
    if name in ("ghv_point_mass", "ghv_point_mass_glide"):
        from ..propulsion import PropulsionOptions
        from ..vehicles.ghv import build
        try:
            opts = PropulsionOptions(**(propulsion or {}))
            return build("point_mass", propulsion_options=opts)
        except GHVInputError as exc:
            raise ProblemFileError(path, "problem.propulsion", str(exc)) from None
    raise ProblemFileError(path, "problem.model", f"unknown model {name!r}; valid: {', '.join(MODELS)}")


class _Reader:
    def __init__(self, path):
        self.path = Path(path)

    def fail(self, key, reason):
        raise ProblemFileError(self.path, key, reason)

    def check_keys(self, table, allowed, where):
        if not isinstance(table, dict):
            self.fail(where, f"expected a table, got {type(table).__name__}")
        for k in table:
            if k not in allowed:
                self.fail(f"{where}.{k}" if where else k, f"unknown key; valid: {', '.join(sorted(allowed))}")

    def convert(self, value, unit, lib_unit, key):
        if unit is None:
            self.fail(key, f"missing unit (the value is in {lib_unit!r}; give unit = ...)")
        table = UNITS.get(lib_unit, {lib_unit: 1.0})
        if unit not in table:
            self.fail(key, f"unit {unit!r} does not fit {lib_unit!r}; use one of {', '.join(u for u in table if u)}")
        f = table[unit]
        if isinstance(value, list):
            return [self.number(v, key) * f for v in value]
        return self.number(value, key) * f

    def number(self, v, key):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            self.fail(key, f"expected a finite number, got {v!r}")
        return float(v)

    def bound(self, entry, lib_unit, key, allow_guess=False):
        """``{value}`` or ``{lower, upper}`` -> (lo, hi) in library units (and the guess)."""
        allowed = {"value", "lower", "upper", "unit"} | ({"guess"} if allow_guess else set())
        self.check_keys(entry, allowed, key)
        unit = entry.get("unit")
        if lib_unit == "-" and unit is None:
            unit = "-"
        conv = lambda k: self.convert(entry[k], unit, lib_unit, f"{key}.{k}")  # noqa: E731
        if "value" in entry:
            if "lower" in entry or "upper" in entry:
                self.fail(key, "give value, or lower/upper, not both")
            v = conv("value")
            out = (v, v)
        else:
            if "lower" not in entry and "upper" not in entry and "guess" not in entry:
                self.fail(key, "give value, lower or upper")
            lo = conv("lower") if "lower" in entry else -np.inf
            hi = conv("upper") if "upper" in entry else np.inf
            if lo > hi:
                self.fail(key, f"lower bound {entry['lower']} > upper bound {entry['upper']}")
            out = (lo, hi)
        if allow_guess:
            return out, (conv("guess") if "guess" in entry else None)
        return out


def load(path, overrides=None):
    """Read a problem file.  ``overrides``: ``{'transcription': ..., 'intervals': ...}`` (CLI options)."""
    r = _Reader(path)
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
    except FileNotFoundError:
        raise ProblemFileError(path, "<file>", "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ProblemFileError(path, "<syntax>", str(exc)) from None
    r.check_keys(doc, SECTION_KEYS, "")
    prob = doc.get("problem")
    if prob is None:
        r.fail("problem", "missing")
    r.check_keys(prob, PROBLEM_KEYS, "problem")
    if "name" not in prob:
        r.fail("problem.name", "missing")
    if "mesh_tolerance" in prob and not (r.number(prob["mesh_tolerance"], "problem.mesh_tolerance") > 0):
        r.fail("problem.mesh_tolerance", "must be positive")
    if "corridor_psf" in prob:
        if not isinstance(prob["corridor_psf"], list):
            r.fail("problem.corridor_psf", "expected a list of dynamic pressures [psf]")
        for i, q in enumerate(prob["corridor_psf"]):
            r.number(q, f"problem.corridor_psf[{i}]")
    relax = prob.get("relax_first")
    if relax is not None and (not isinstance(relax, list) or not all(isinstance(n, str) for n in relax)):
        r.fail("problem.relax_first", "expected a list of path-constraint names, e.g. [\"Cm_cg\"]")
    prop = prob.get("propulsion", {})
    r.check_keys(prop, PROPULSION_KEYS, "problem.propulsion")
    for k, v in prop.items():
        if k.endswith("_mach"):
            if not isinstance(v, list) or len(v) != 2:
                r.fail(f"problem.propulsion.{k}", "expected [start, end] Mach numbers")
            prop[k] = tuple(r.number(x, f"problem.propulsion.{k}") for x in v)
        else:
            r.check_keys(v, {"value", "unit"}, f"problem.propulsion.{k}")
            prop[k] = r.convert(v.get("value"), v.get("unit"), "s", f"problem.propulsion.{k}")
    base = {k: prob[k] for k in ("model", "transcription", "intervals", "degree") if k in prob}
    base.update({k: v for k, v in (overrides or {}).items() if v is not None})
    phase_tables = doc.get("phase") or [{k: doc[k] for k in PHASE_SECTIONS if k in doc}]
    if "phase" in doc:
        for k in PHASE_SECTIONS:
            if k in doc:
                r.fail(k, "with [[phase]] tables, put this inside each phase")
    models = {}
    phases = []
    for i, pt in enumerate(phase_tables):
        where = f"phase[{i}]" if "phase" in doc else ""
        r.check_keys(pt, PHASE_KEYS, where)
        opts = {**base, **{k: pt[k] for k in ("model", "transcription", "intervals", "degree") if k in pt}}
        if "phase" in doc:
            opts.update({k: v for k, v in (overrides or {}).items() if v is not None})
        pre = (where + ".") if where else ""
        mname = opts.get("model")
        if mname is None:
            r.fail(pre + "model", "missing (problem.model or the phase's model)")
        if mname not in models:
            models[mname] = build_model(mname, r.path, prop)
        phases.append(_phase(r, pt, models[mname], mname, opts, pre, pt.get("name", f"phase{i}"), first=i == 0))
    for n in relax or ():
        if not any(n in ph.path for ph in phases):
            r.fail("problem.relax_first", f"{n!r} is not a path constraint of any phase")
    obj = doc.get("objective")
    if obj is None:
        r.fail("objective", "missing")
    r.check_keys(obj, {"maximize", "minimize", "integral", "sense", "phase"}, "objective")
    if "integral" in obj:
        sense = obj.get("sense", "min")
        objective = Objective("integral", obj["integral"], sense)
        names = phases[0].model.outputs
        if obj["integral"] not in names:
            r.fail("objective.integral", f"unknown output {obj['integral']!r}")
    else:
        if ("maximize" in obj) == ("minimize" in obj):
            r.fail("objective", "give exactly one of maximize, minimize or integral")
        name = obj.get("maximize", obj.get("minimize"))
        sense = "max" if "maximize" in obj else "min"
        if name == "final_time":
            objective = Objective("final_time", "", sense)
        else:
            ph = obj.get("phase", -1)
            if name not in phases[ph].model.states:
                r.fail("objective", f"unknown state {name!r}; valid: {', '.join(phases[ph].model.states.names)}")
            objective = Objective("final", name, sense, ph)
    ipopt = doc.get("ipopt", {})
    return Problem(prob["name"], phases, objective, prob.get("description", ""), ipopt,
                   mesh_tolerance=prob.get("mesh_tolerance"), corridor_psf=prob.get("corridor_psf"), source=str(path),
                   relax_first=relax)


def _phase(r, pt, model, mname, opts, pre, name, first=True):
    tr = opts.get("transcription", "hermite_simpson")
    if tr not in TRANSCRIPTIONS:
        r.fail(pre + "transcription", f"{tr!r} is not one of {', '.join(TRANSCRIPTIONS)}")
    intervals = opts.get("intervals", 50)
    if not isinstance(intervals, int) or intervals < 1:
        r.fail(pre + "intervals", f"must be a positive integer, got {intervals!r}")
    degree = opts.get("degree", 3)
    if not isinstance(degree, int) or not 1 <= degree <= 9:
        r.fail(pre + "degree", f"must be an integer 1..9, got {degree!r}")
    time = pt.get("time", {})
    r.check_keys(time, {"initial", "final"}, pre + "time")
    # the first phase starts at t = 0 unless told; a later one starts when the one before ends (free)
    t0 = r.bound(time.get("initial", {"value": 0.0, "unit": "s"} if first else {"lower": 0.0, "unit": "s"}), "s",
                 pre + "time.initial")
    (tf, tf_guess) = r.bound(time["final"], "s", pre + "time.final", allow_guess=True) if "final" in time else \
        ((1.0, 1e5), None)

    def named(section, table, outputs=None):
        """``{name: bound}`` of ``table`` (and, when given, of ``outputs`` as a second dict)."""
        out, out_y = {}, {}
        sec = pt.get(section, {})
        if not isinstance(sec, dict):
            r.fail(pre + section, "expected a table")
        for key, entry in sec.items():
            full = f"{pre}{section}.{key}"
            if key in table:
                out[key] = r.bound(entry, table[key].unit, full)
            elif outputs is not None and key in outputs:
                out_y[key] = r.bound(entry, outputs[key].unit, full)
            else:
                valid = table.names + (outputs.names if outputs is not None else [])
                r.fail(full, f"{mname} has no such {'output' if section == 'path' else 'signal'}; valid: "
                             f"{', '.join(valid)}")
        return (out, out_y) if outputs is not None else out

    m = model
    initial, initial_y = named("initial", m.states, m.outputs)
    final, final_y = named("final", m.states, m.outputs)
    bounds = pt.get("bounds", {})
    sb, cb = {}, {}
    for key, entry in bounds.items():
        full = f"{pre}bounds.{key}"
        if key in m.states:
            sb[key] = r.bound(entry, m.states[key].unit, full)
        elif key in m.controls:
            cb[key] = r.bound(entry, m.controls[key].unit, full)
        else:
            r.fail(full, f"{mname} has no state or control {key!r}")
    path_c = named("path", m.outputs)
    guess_t = pt.get("guess", {})
    r.check_keys(guess_t, {"initial", "final", "controls"}, pre + "guess")
    guess = {"initial": {}, "final": {}, "controls": {}}
    for where in ("initial", "final"):
        for key, entry in guess_t.get(where, {}).items():
            full = f"{pre}guess.{where}.{key}"
            if key not in m.states:
                r.fail(full, f"{mname} has no state {key!r}")
            r.check_keys(entry, {"value", "unit"}, full)
            guess[where][key] = r.convert(entry.get("value"), entry.get("unit", "-" if m.states[key].unit == "-" else None),
                                          m.states[key].unit, full)
    for key, entry in guess_t.get("controls", {}).items():
        full = f"{pre}guess.controls.{key}"
        if key not in m.controls:
            r.fail(full, f"{mname} has no control {key!r}")
        r.check_keys(entry, {"value", "unit"}, full)
        v = r.convert(entry.get("value"), entry.get("unit", "-" if m.controls[key].unit == "-" else None),
                      m.controls[key].unit, full)
        guess["controls"][key] = tuple(v) if isinstance(v, list) else v
    if tf_guess is not None:
        guess["final_time_s"] = tf_guess
    params = np.array(m.default_params, dtype=float)
    ptab = pt.get("parameters", {})
    r.check_keys(ptab, set(m.params.names), pre + "parameters")
    for key, entry in ptab.items():
        full = f"{pre}parameters.{key}"
        r.check_keys(entry, {"value", "unit"}, full)
        if "value" not in entry:
            r.fail(full, "give value")
        sig = m.params[key]
        v = r.convert(entry["value"], entry.get("unit"), sig.unit, full)
        if not sig.lower <= v <= sig.upper:
            r.fail(full, f"{v:g} {sig.unit} is outside the valid range [{sig.lower:g}, {sig.upper:g}] {sig.unit}")
        params[m.params.index(key)] = v
    if mname == "ghv_point_mass_glide":
        cb["throttle"] = (0.0, 0.0)          # unpowered
    return Phase(m, name, intervals, tr, degree, t0, tf, initial, final, sb, cb, path_c, guess, params=params,
                 initial_outputs=initial_y, final_outputs=final_y)
