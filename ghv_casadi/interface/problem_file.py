"""TOML problem files (the ``ocp/`` folder), read into a :class:`~.problem.Problem`.

Schema (every dimensioned value carries its unit; angles may be given in ``deg``)::

    [problem]
    name = "shuttle_reentry"            # required
    description = "..."
    model = "shuttle"                    # a vehicle: shuttle | ghv_point_mass | module:function |
                                         # path/to/file.py:function (relative to this file)
    transcription = "hermite_simpson"    # trapezoidal | hermite_simpson | radau
    intervals = 100
    degree = 3                           # radau only
    mesh_tolerance = 1e-6                # optional: refine the mesh to this scaled error
    link_controls = ["alpha", "bank"]    # optional: these controls continuous across the phase junctions
    jettison = ["weight"]                # optional: these states may drop (never rise) at the junctions
    relax_first = ["Cm_cg"]              # optional: solve first without these path constraints, then
                                         # the full problem from that solution (ghv_casadi.optimal_control.driver)
    corridor_psf = [500, 2260]           # optional: dynamic-pressure lines drawn on the plots

    [problem.options]                    # optional: the vehicle builder's options, read by
                                         # ghv_casadi.interface.vehicle_spec (numbers, strings, lists,
                                         # {value, unit}, nested tables, "file:PATH" relative to this
                                         # file); ``ghv optimize --option KEY=VALUE`` replaces one.
                                         # The GHV's: docs/model.md (e.g. propulsion = { model =
                                         # "tm102610" }, calibration = "wind_tunnel", aero = "file:fit.json").
                                         # The former [problem] keys propulsion, aero and aero_calibration
                                         # still work, with a deprecation message.

    [objective]
    maximize = "latitude"                # a state or an output at the final time; or minimize = "...",
    # integral = "fuel_flow"             # with sense = "min" | "max": an output integrated over time
    # minimize = "final_time"
    rate_penalty = { bank = 1e-6 }       # optional: weight * integral of (du/dtau)^2 of these controls
                                         # (scaled, tau the normalised phase time) added to the cost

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
    # file = "earlier.csv", phase = "glide"   # or: the histories of a phase of a solution file of
                                         # ghv optimize -o (.csv or .json) for what the table does not name

    [parameters]                         # model parameters (default: the model's), e.g. a c.g. shift
    xcg_offset = { value = -4, unit = "ft" }

    limits = ["heating_rate", "load_factor", "control_margin"]
                                         # optional: the vehicle's own limits by name (Vehicle.limits:
                                         # path constraints, intersected with [path]; "control_margin":
                                         # each surface its margin inside its travel, Vehicle.control_margins)

    [[phase]]                            # optional: several phases; each may hold the tables above
    name = "turbojet"                    # (time, initial, final, bounds, path, guess, parameters,
                                         #  model, options, transcription, intervals, degree)
    options = { propulsion = { model = "keshmiri" } }   # optional: this phase's builder options, over
                                         # [problem.options] (e.g. another engine model for one phase)

An unknown key, a missing or unknown unit, a bound with lower > upper, or a name the model does not
have raises :class:`ProblemFileError` naming the file, the key and the reason.
"""

import numpy as np

from ..errors import GHVInputError
from ..optimal_control.nlp import check_ipopt_options
from ..optimal_control.problem import Objective, Phase, Problem
from . import vehicle_spec
from .solution_file import SolutionFileError, trajectory_guess
from .toml_reader import MAX_FILE_BYTES, ProblemFileError, TomlReader  # noqa: F401 (re-exported)

#: ``[problem]`` keys that were vehicle options before ``[problem.options]`` (still read, with a
#: deprecation message): former key -> option
FORMER_OPTION_KEYS = {"propulsion": "propulsion", "aero": "aero", "aero_calibration": "calibration"}
#: the former keywords of :func:`load_problem` -> the option each sets
FORMER_KEYWORDS = {"propulsion_model": ("propulsion", "model"), "aero_calibration": ("calibration",)}
SECTION_KEYS = {"problem", "objective", "time", "initial", "final", "bounds", "path", "guess", "parameters", "phase",
                "limits", "design_margins",
                "ipopt"}
PHASE_SECTIONS = ("time", "initial", "final", "bounds", "path", "guess", "parameters", "design_margins", "limits")
PHASE_KEYS = {"name", "model", "options", "transcription", "intervals", "degree", *PHASE_SECTIONS}
PROBLEM_KEYS = {"name", "description", "model", "options", "transcription", "intervals", "degree", "mesh_tolerance",
                "corridor_psf", "relax_first", "link_controls", "jettison", *FORMER_OPTION_KEYS}


PHASE_OPTIONS = ("model", "transcription", "intervals", "degree")


def load(path, overrides=None, options=None):
    """Read a problem file.  ``overrides``: ``{'transcription': ..., 'intervals': ...}`` (CLI options);
    ``options``: vehicle options over the file's ``[problem.options]`` (a nested table key by key:
    ``{'propulsion': {'model': 'tm102610'}}`` replaces the engine model and keeps the file's other
    propulsion options).

    The file is read section by section (:func:`_problem_section`, :func:`_phase`, :func:`_objective`);
    what the problem classes validate themselves (a transcription's name, interval counts, a bound's
    order, signal names) is validated there once and reported here with the file and key.
    """
    r = TomlReader(path)
    doc = r.read()
    r.check_keys(doc, SECTION_KEYS, "")
    prob, vehicle_options, option_keys = _problem_section(r, doc)
    vehicle_options = vehicle_spec.merged(vehicle_options, options or {})
    base = {k: prob[k] for k in PHASE_OPTIONS if k in prob}
    cli = {k: v for k, v in (overrides or {}).items() if v is not None}
    many = "phase" in doc
    if many:
        for k in PHASE_SECTIONS:
            if k in doc:
                r.fail(k, "with [[phase]] tables, put this inside each phase")
        if not isinstance(doc["phase"], list) or not doc["phase"]:
            r.fail("phase", "expected one or more [[phase]] tables")
    phase_tables = doc["phase"] if many else [{k: doc[k] for k in PHASE_SECTIONS if k in doc}]
    models, phases = {}, []
    for i, pt in enumerate(phase_tables):
        pre = f"phase[{i}]." if many else ""
        r.check_keys(pt, PHASE_KEYS, pre.rstrip("."))
        opts = {**base, **{k: pt[k] for k in PHASE_OPTIONS if k in pt}, **cli}
        mname = opts.get("model")
        if mname is None:
            r.fail(pre + "model", "missing (problem.model or the phase's model)")
        if not isinstance(mname, str):
            r.fail(pre + "model", f"expected a vehicle name, got {mname!r}")
        phase_options, keys, where = vehicle_options, option_keys, "problem.options"
        if "options" in pt:          # the phase's own builder options, over [problem.options]
            own = vehicle_spec.read_options(r, pt["options"], pre + "options", r.path.parent)
            phase_options = vehicle_spec.merged(own, options or {})
            phase_options = vehicle_spec.merged(vehicle_options, phase_options)
            keys, where = {k: pre + "options." + k for k in own}, pre + "options"
            keys = {**option_keys, **keys}
        mkey = (mname, repr(sorted(phase_options.items())))
        if mkey not in models:
            key = pre + "model" if "model" in pt else "problem.model"
            models[mkey] = vehicle_spec.build(r, mname, phase_options, key, keys, where)
        phases.append(_phase(r, pt, models[mkey], opts, pre, pt.get("name", f"phase{i}"), first=i == 0))
    objective = _objective(r, doc, phases)
    ipopt = r.table(doc.get("ipopt", {}), "ipopt")
    r.build(lambda f: f"ipopt.{f}", check_ipopt_options, ipopt)
    keys = {"relax_first": "problem.relax_first", "link_controls": "problem.link_controls",
            "jettison": "problem.jettison",
            "objective": "objective", "phases": "phase",
            "objective.rate_penalty": "objective.rate_penalty"}
    return r.build(lambda f: keys.get(f, "problem"), Problem, prob["name"], phases, objective,
                   prob.get("description", ""), ipopt,
                   mesh_tolerance=prob.get("mesh_tolerance"), corridor_psf=prob.get("corridor_psf"), source=str(path),
                   relax_first=prob.get("relax_first"), link_controls=prob.get("link_controls"),
                   jettison=prob.get("jettison"))


def _problem_section(r, doc):
    """The ``[problem]`` table with its numbers checked, its vehicle options (``[problem.options]``
    and the former keys) and the file key of each option."""
    prob = doc.get("problem")
    if prob is None:
        r.fail("problem", "missing")
    r.check_keys(prob, PROBLEM_KEYS, "problem")
    if "name" not in prob:
        r.fail("problem.name", "missing")
    if not isinstance(prob["name"], str):
        r.fail("problem.name", f"expected a string, got {prob['name']!r}")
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
    for key, example in (("link_controls", '["alpha", "bank"]'), ("jettison", '["weight"]')):
        names = prob.get(key)
        if names is not None and (not isinstance(names, list) or not all(isinstance(n, str) for n in names)):
            r.fail(f"problem.{key}", f"expected a list of names, e.g. {example}")
    base = r.path.parent
    options = vehicle_spec.read_options(r, prob.get("options", {}), "problem.options", base)
    former, option_keys = vehicle_spec.deprecated(r, prob, FORMER_OPTION_KEYS, "problem")
    for option, value in former.items():
        key = option_keys[option]
        if option in options:
            r.fail(key, f"also given as problem.options.{option}: give it once, in [problem.options]")
        if key == "problem.propulsion":
            r.table(value, key)                    # as it was read before [problem.options]
        if key == "problem.aero" and not isinstance(value, str):
            r.fail(key, f"expected a string (e.g. \"file:fit.json\"), got {value!r}")
        old = key.removeprefix("problem.")
        options[option] = vehicle_spec.read_options(r, {old: value}, "problem", base)[old]
    return prob, options, option_keys


def _objective(r, doc, phases):
    """The ``[objective]`` table: ``maximize``/``minimize`` a final state or ``final_time``, or ``integral``."""
    obj = doc.get("objective")
    if obj is None:
        r.fail("objective", "missing")
    r.check_keys(obj, {"maximize", "minimize", "integral", "sense", "phase", "rate_penalty"}, "objective")
    pen = obj.get("rate_penalty", {})
    if not isinstance(pen, dict):
        r.fail("objective.rate_penalty", f"expected a table {{control = weight}}, got {pen!r}")
    pen = {k: r.number(v, f"objective.rate_penalty.{k}") for k, v in pen.items()}
    if "integral" in obj:
        return r.build(lambda f: f or "objective", Objective, "integral", obj["integral"], obj.get("sense", "min"),
                       rate_penalty=pen)
    if ("maximize" in obj) == ("minimize" in obj):
        r.fail("objective", "give exactly one of maximize, minimize or integral")
    name = obj.get("maximize", obj.get("minimize"))
    sense = "max" if "maximize" in obj else "min"
    if name == "final_time":
        return r.build(lambda f: f or "objective", Objective, "final_time", "", sense, rate_penalty=pen)
    ph = obj.get("phase", -1)
    if isinstance(ph, bool) or not isinstance(ph, int) or not -len(phases) <= ph < len(phases):
        r.fail("objective.phase", f"expected a phase index from {-len(phases)} to {len(phases) - 1}, got {ph!r}")
    m = phases[ph].model
    if not isinstance(name, str) or (name not in m.states and name not in m.outputs):
        r.fail("objective", f"unknown state or output {name!r}; valid: {', '.join(m.states.names)}, final_time "
                            f"or an output ({', '.join(m.outputs.names)})")
    return r.build(lambda f: f or "objective", Objective, "final", name, sense, ph, rate_penalty=pen)


def _phase(r, pt, model, opts, pre, name, first=True):
    """One phase: its options, time, boundary conditions, bounds, path constraints, guess, parameters."""
    t0, tf, tf_guess = _time(r, pt.get("time", {}), pre, first)
    initial, initial_y = _named(r, pt, "initial", model, pre, model.states, model.outputs)
    final, final_y = _named(r, pt, "final", model, pre, model.states, model.outputs)
    sb, cb = _named(r, pt, "bounds", model, pre, model.states, model.controls)
    path_c, _ = _named(r, pt, "path", model, pre, model.outputs)
    _vehicle_limits(r, pt.get("limits", []), model, pre, path_c, cb)
    guess = _guess(r, pt.get("guess", {}), model, pre)
    if tf_guess is not None:
        guess["final_time_s"] = tf_guess
    params = _parameters(r, pt.get("parameters", {}), model, pre)
    vehicle_params = None
    if pt.get("design_margins"):
        # the plan solved for a vehicle with these values; the vehicle itself keeps ``parameters``
        vehicle_params = params
        params = _parameters(r, pt["design_margins"], model, pre, "design_margins", base=vehicle_params)
    for key in ("intervals", "degree"):
        if key in opts and (isinstance(opts[key], bool) or not isinstance(opts[key], int)):
            r.fail(pre + key, f"must be an integer, got {opts[key]!r}")
    file_keys = {"final_time_s": "time.final", "initial_time_s": "time.initial", "state_bounds": "bounds",
                 "control_bounds": "bounds", "initial_outputs": "initial", "final_outputs": "final"}

    def key(field):
        return pre + file_keys.get(field.split(".")[0], field)

    return r.build(key, Phase, model, name, opts.get("intervals", 50), opts.get("transcription", "hermite_simpson"),
                   opts.get("degree", 3), t0, tf, initial, final, sb, cb, path_c, guess, params=params,
                   initial_outputs=initial_y, final_outputs=final_y, vehicle_params=vehicle_params)


def _intersect(table, name, lo, hi):
    a, b = table.get(name, (-np.inf, np.inf))
    table[name] = (max(a, -np.inf if lo is None else lo), min(b, np.inf if hi is None else hi))


def _vehicle_limits(r, names, model, pre, path_c, control_bounds):
    """The phase's ``limits = [...]``: the vehicle's named limits added to ``path_c`` and, for
    ``control_margin``, each surface's travel less its margin added to ``control_bounds`` (both
    intersected with what the file states)."""
    key = pre + "limits"
    vehicle = model.vehicle
    known = sorted(vehicle.limits) + (["control_margin"] if vehicle.control_margins else [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        r.fail(key, f"expected a list of limit names, e.g. [\"heating_rate\"]; {model.name} has: "
                    f"{', '.join(known) or 'none'}")
    for name in names:
        if name not in known:
            r.fail(key, f"{model.name} has no limit {name!r}; its limits: {', '.join(known) or 'none'}")
        if name == "control_margin":
            for control, margin in vehicle.control_margins.items():
                if control in model.controls:
                    sig = model.controls[control]
                    lo, hi = control_bounds.get(control, (sig.lower, sig.upper))
                    if lo == hi:             # held at a value: no travel to keep
                        continue
                    _intersect(control_bounds, control, sig.lower + margin, sig.upper - margin)
            continue
        lim = vehicle.limits[name]
        if lim["signal"] not in model.outputs:
            r.fail(key, f"{name}: {model.name} has no output {lim['signal']!r}")
        _intersect(path_c, lim["signal"], lim["lower"], lim["upper"])


def _time(r, time, pre, first):
    """(initial time bounds, final time bounds, final-time guess) [s].  The first phase starts at t = 0
    unless told; a later one at a free time (linked to the end of the one before)."""
    r.check_keys(time, {"initial", "final"}, pre + "time")
    t0 = r.bound(time.get("initial", {"value": 0.0, "unit": "s"} if first else {"lower": 0.0, "unit": "s"}), "s",
                 pre + "time.initial")
    if "final" not in time:
        return t0, (1.0, 1e5), None
    tf, guess = r.bound(time["final"], "s", pre + "time.final", allow_guess=True)
    return t0, tf, guess


def _named(r, pt, section, model, pre, first, second=None):
    """``({name: bound} of the first table, {name: bound} of the second})`` of a section whose keys
    name signals of ``first`` (e.g. states) or ``second`` (e.g. outputs, or controls)."""
    out, out2 = {}, {}
    sec = pt.get(section, {})
    if not isinstance(sec, dict):
        r.fail(pre + section, "expected a table")
    for key, entry in sec.items():
        full = f"{pre}{section}.{key}"
        if key in first:
            out[key] = r.bound(entry, first[key].unit, full)
        elif second is not None and key in second:
            out2[key] = r.bound(entry, second[key].unit, full)
        else:
            valid = first.names + (second.names if second is not None else [])
            kinds = " or ".join(t.kind for t in (first, second) if t is not None)
            r.fail(full, f"{model.name} has no {kinds} {key!r}; valid: {', '.join(valid)}")
    return out, out2


def _guess(r, guess_t, model, pre):
    """The ``[guess]`` table: initial and final state values, control values or ``[start, end]``, and
    ``file`` (with ``phase``): a solution file of ``ghv optimize -o`` whose phase's histories give the
    rest (:mod:`.solution_file`; the path relative to the problem file)."""
    r.check_keys(guess_t, {"initial", "final", "controls", "file", "phase"}, pre + "guess")
    guess = {"initial": {}, "final": {}, "controls": {}}
    if "file" in guess_t or "phase" in guess_t:
        path, name = guess_t.get("file"), guess_t.get("phase")
        if not isinstance(path, str) or not path:
            r.fail(pre + "guess.file", f"expected the path of a solution file (.csv or .json), got {path!r}")
        if not isinstance(name, str) or not name:
            r.fail(pre + "guess.phase", f"expected the name of a phase of {path}, got {name!r}")
        try:
            guess["trajectory"] = trajectory_guess(r.path.parent / path, name, model)
        except (SolutionFileError, GHVInputError) as exc:
            r.fail(pre + "guess.file", str(exc))
    for where, table in (("initial", model.states), ("final", model.states), ("controls", model.controls)):
        entries = guess_t.get(where, {})
        r.check_keys(entries, set(table.names), f"{pre}guess.{where}")
        for key, entry in entries.items():
            full = f"{pre}guess.{where}.{key}"
            r.check_keys(entry, {"value", "unit"}, full)
            unit = table[key].unit
            v = r.convert(entry.get("value"), entry.get("unit", "-" if unit == "-" else None), unit, full,
                          allow_list=where == "controls")
            if isinstance(v, list) and len(v) != 2:
                r.fail(full, "expected a number or [start, end]")
            guess[where][key] = tuple(v) if isinstance(v, list) else v
    return guess


def _parameters(r, ptab, model, pre, section="parameters", base=None):
    """Model parameters (default: ``base``, else the model's), each within its signal's range;
    ``section``: the table's name in the file."""
    params = np.array(model.default_params if base is None else base, dtype=float)
    r.check_keys(ptab, set(model.params.names), pre + section)
    for key, entry in ptab.items():
        full = f"{pre}{section}.{key}"
        r.check_keys(entry, {"value", "unit"}, full)
        if "value" not in entry:
            r.fail(full, "give value")
        sig = model.params[key]
        v = r.convert(entry["value"], entry.get("unit"), sig.unit, full)
        if not sig.lower <= v <= sig.upper:
            r.fail(full, f"{v:g} {sig.unit} is outside the valid range [{sig.lower:g}, {sig.upper:g}] {sig.unit}")
        params[model.params.index(key)] = v
    return params


def resolve(path):
    """``path`` as given, or, when no such file exists, the built-in problem of that name
    (``ocp/`` of the package, e.g. ``'shuttle_reentry.toml'``)."""
    from ..core.data import ocp_dir, resolve_in
    return resolve_in(path, ocp_dir())


def load_problem(path, overrides=None, options=None, **former_keywords):
    """Read a problem file (a path, or the name of a built-in one, e.g. ``'ascent.toml'``); see :func:`load`.

    ``former_keywords``: ``propulsion_model`` and ``aero_calibration``, the former spellings of
    ``options={'propulsion': {'model': ...}}`` and ``options={'calibration': ...}`` (deprecated)."""
    import warnings

    from ..errors import GHVDeprecationWarning
    former = {}
    for keyword, given in former_keywords.items():
        if keyword not in FORMER_KEYWORDS:
            raise TypeError(f"load_problem() got an unexpected keyword argument {keyword!r}")
        option = FORMER_KEYWORDS[keyword]
        if given is not None:
            value = {option[0]: {option[1]: given}} if len(option) == 2 else {option[0]: given}
            former = vehicle_spec.merged(former, value)
    if former:
        warnings.warn("load_problem(propulsion_model=, aero_calibration=) is deprecated; give "
                      f"options={former!r}", GHVDeprecationWarning, stacklevel=2)
    return load(resolve(path), overrides, vehicle_spec.merged(former, options or {}))
