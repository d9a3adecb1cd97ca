"""TOML simulation scenario files (the ``scenarios/`` folder), read into a :class:`Scenario`.

Same conventions as the problem files: every dimensioned value carries its unit, unknown keys are
refused, and an error names the file, the key and the reason.  Schema::

    [scenario]
    name = "reentry_pitch_hold_pid"          # required
    description = "..."
    model = "ghv"                             # a vehicle (see ghv_casadi.vehicles)
    options = { eom = "spherical" }           # the vehicle builder's options
    duration = { value = 100, unit = "s" }
    parameters = { xcg_offset = { value = -4, unit = "ft" } }

    [initial]                                 # a flight condition ...
    mach = 10
    altitude = { value = 60, unit = "km" }
    alpha = { value = 3, unit = "deg" }      # also gamma, heading, beta, bank, latitude, longitude
    weight = { value = 150000, unit = "lbf" }
    pitch_trim = true                         # set the pitch axis so q_dot = 0 at the start
    controls = { throttle = { value = 0 } }   # base controls (the rest: 0, or the trim's)
    # ... or a trim:  trim = "level" (the vehicle's trim modes) with mach, altitude, weight [, gamma]

    [inputs]                                  # test signals added to the base controls
    right_elevon = { signal = "doublet", amplitude = { value = 1, unit = "deg" },
                     pulse = { value = 1, unit = "s" }, start = { value = 1, unit = "s" } }
    # signal = "constant" (value) | "step" (amplitude, start) | "doublet" | "3211" (amplitude,
    # pulse, start) | "table" (times = { value = [...], unit = "s" }, values = { value = [...], unit })
    # a name "pitch" / "roll" / "yaw" drives the vehicle's control axis (e.g. both elevons)

    [[controller]]                            # none, one or several
    type = "pitch_pid"                        # a kind in closed_loop.CONTROLLERS: pitch_pid | pitch_ndi | lqr |
    variable = "alpha"                        #   lateral_sas built in; each declares its parameters
    command = { value = 3, unit = "deg" }     #   (Controller.parameters: name, unit, required), listed
    kp = { value = 17, unit = "-" }           #   in docs/simulation.md

    [actuators]
    enabled = true                            # the vehicle's actuators in the loop (default true)

    [integrator]
    method = "rk4"                            # rk4 | cvodes
    step = { value = 0.01, unit = "s" }       # rk4 step; the output step defaults to it
    output_step = { value = 0.01, unit = "s" }
    rtol = 1e-8                               # cvodes
    atol = 1e-8
    lmm = "bdf"                               # cvodes: bdf | adams

    [events]                                  # stop events (reported as the result, not an error)
    validity = true                           # leaving the aero data's alpha / Mach range (default true)
    vehicle_limits = true                     # reaching the vehicle's flight limits (Vehicle.limits: for the
                                              # GHV heating, load factor, q; default true), so a flight
                                              # ends where the vehicle would be damaged
    limits = { dynamic_pressure = { upper = 3000, unit = "psf" }, load_factor = { lower = -3, upper = 3 } }
"""
from dataclasses import dataclass, field

import numpy as np

from ..analysis import inputs as sig
from ..analysis.closed_loop import CONTROLLERS, Limit, axis_map
from ..errors import GHVInputError
from ..physics.eom.rigid_body import is_rigid_body
from . import vehicle_spec
from .toml_reader import ProblemFileError, TomlReader

SECTIONS = {"scenario", "initial", "inputs", "controller", "actuators", "integrator", "events"}
SCENARIO_KEYS = {"name", "description", "model", "options", "duration", "parameters"}
INITIAL_KEYS = {"trim", "mach", "altitude", "alpha", "gamma", "heading", "beta", "bank", "weight", "latitude",
                "longitude", "pitch_trim", "controls"}
ANGLES = ("alpha", "gamma", "heading", "beta", "bank", "latitude", "longitude")
INTEGRATOR_KEYS = {"method", "step", "output_step", "rtol", "atol", "lmm", "compile"}
SIGNAL_KEYS = {"constant": {"value"}, "step": {"amplitude", "start"}, "doublet": {"amplitude", "pulse", "start"},
               "3211": {"amplitude", "pulse", "start"}, "table": {"times", "values"}}


@dataclass
class Scenario:
    """A simulation read from a file: the model, the start, the inputs, the controllers, how to integrate."""

    name: str
    description: str
    path: str
    model: object
    x0: np.ndarray
    u0: np.ndarray
    params: np.ndarray
    duration_s: float
    inputs: dict = field(default_factory=dict)
    controllers: list = field(default_factory=list)
    actuators: bool = True
    method: str = "rk4"
    dt_s: float = 0.01
    output_dt_s: float = None
    rtol: float = 1e-8
    atol: float = 1e-8
    lmm: str = "bdf"
    compile: object = "auto"
    validity: bool = True
    limits: list = field(default_factory=list)
    initial: dict = field(default_factory=dict)

    def simulator(self):
        """The :class:`~ghv_casadi.analysis.simulate.Simulator` of this scenario."""
        from ..analysis.simulate import Simulator
        return Simulator(self.model, self.x0, self.u0, self.params, inputs=self.inputs, controllers=self.controllers,
                         actuators=None if self.actuators else (), method=self.method, dt_s=self.dt_s,
                         output_dt_s=self.output_dt_s, rtol=self.rtol, atol=self.atol, limits=self.limits,
                         validity=self.validity, compile=self.compile, lmm=self.lmm)

    def run(self, progress=None):
        """Simulate the scenario -> :class:`~ghv_casadi.analysis.simulate.Simulation`."""
        return self.simulator().run(self.duration_s, progress=progress)


def resolve(path):
    """``path`` as given, or the built-in scenario of that name (``scenarios/`` of the package)."""
    from ..core.data import resolve_in, scenarios_dir
    return resolve_in(path, scenarios_dir())


def load(path):
    """Read a scenario file (a path or the name of a built-in one) -> :class:`Scenario`."""
    path = resolve(path)
    r = TomlReader(path)
    doc = r.read()
    r.check_keys(doc, SECTIONS, "")
    if "scenario" not in doc:
        r.fail("scenario", "missing")
    sc = r.table(doc["scenario"], "scenario")
    r.check_keys(sc, SCENARIO_KEYS, "scenario")
    for key in ("name", "model"):
        if not isinstance(sc.get(key), str):
            r.fail(f"scenario.{key}", "missing (a string)" if key not in sc else f"expected a string, got {sc[key]!r}")
    options = vehicle_spec.read_options(r, sc.get("options", {}), "scenario.options", r.path.parent)
    model = vehicle_spec.build(r, sc["model"], options, "scenario.model", options_key="scenario.options")
    if not is_rigid_body(model):
        r.fail("scenario.model", f"{model.name} is not a 6-DOF model (simulation scenarios fly the rigid body)")
    if "duration" not in sc:
        r.fail("scenario.duration", "missing (e.g. { value = 100, unit = \"s\" })")
    duration = _quantity(r, sc["duration"], "s", "scenario.duration", positive=True)
    params = model.default_params.copy()
    for name, entry in r.table(sc.get("parameters", {}), "scenario.parameters").items():
        key = f"scenario.parameters.{name}"
        if name not in model.params:
            r.fail(key, f"{model.name} has no parameter {name!r}; valid: {', '.join(model.params.names) or 'none'}")
        params[model.params.index(name)] = _quantity(r, entry, model.params[name].unit, key)
    x0, u0, initial = _initial(r, r.table(doc.get("initial", {}), "initial"), model, params)
    inputs = {}
    for name, entry in r.table(doc.get("inputs", {}), "inputs").items():
        for control, s in _input(r, model, name, entry).items():
            inputs[control] = inputs[control] + s if control in inputs else s
    controllers = []
    tables = doc.get("controller", [])
    if not isinstance(tables, list):
        r.fail("controller", "expected [[controller]] tables")
    for i, ct in enumerate(tables):
        controllers.append(_controller(r, model, r.table(ct, f"controller[{i}]"), f"controller[{i}]", x0, u0, params))
    act = r.table(doc.get("actuators", {}), "actuators")
    r.check_keys(act, {"enabled"}, "actuators")
    enabled = act.get("enabled", True)
    if not isinstance(enabled, bool):
        r.fail("actuators.enabled", f"expected true or false, got {enabled!r}")
    integ = _integrator(r, r.table(doc.get("integrator", {}), "integrator"), duration)
    ev = r.table(doc.get("events", {}), "events")
    r.check_keys(ev, {"validity", "limits", "vehicle_limits"}, "events")
    validity = ev.get("validity", True)
    if not isinstance(validity, bool):
        r.fail("events.validity", f"expected true or false, got {validity!r}")
    vehicle_limits = ev.get("vehicle_limits", True)
    if not isinstance(vehicle_limits, bool):
        r.fail("events.vehicle_limits", f"expected true or false, got {vehicle_limits!r}")
    limits = []
    if vehicle_limits:
        for name, lim in model.vehicle.limits.items():
            if name != "corridor" and (lim["signal"] in model.outputs or lim["signal"] in model.states):
                lo, hi = lim["lower"], lim["upper"]
                limits.append(Limit(lim["signal"], -np.inf if lo is None else lo, np.inf if hi is None else hi,
                                    "vehicle limit"))
    for name, entry in r.table(ev.get("limits", {}), "events.limits").items():
        key = f"events.limits.{name}"
        table = model.outputs if name in model.outputs else model.states if name in model.states else None
        if table is None:
            r.fail(key, f"{model.name} has no output or state {name!r}")
        lo, hi = r.bound(entry, table[name].unit, key)
        limits.append(Limit(name, lo, hi, "limit"))
    return Scenario(sc["name"], sc.get("description", ""), str(path), model, x0, u0, params, duration, inputs,
                    controllers, enabled, limits=limits, validity=validity, initial=initial, **integ)


def _quantity(r, entry, lib_unit, key, positive=False, allow_list=False):
    """``{value, unit}`` (a bare number for dimensionless values) in library units."""
    if isinstance(entry, bool):
        r.fail(key, f"expected a number, got {entry!r}")
    if isinstance(entry, (int, float)):
        if lib_unit not in ("-",):
            r.fail(key, f"missing unit (the value is in {lib_unit!r}; give {{ value = ..., unit = ... }})")
        v = r.number(entry, key)
    else:
        r.check_keys(entry, {"value", "unit"}, key)
        if "value" not in entry:
            r.fail(key, "missing value")
        unit = entry.get("unit", "-" if lib_unit == "-" else None)
        v = r.convert(entry["value"], unit, lib_unit, key, allow_list=allow_list)
    if positive and not (np.all(np.asarray(v) > 0)):
        r.fail(key, f"must be positive, got {v!r}")
    return v


def _initial(r, ini, model, params):
    from ..analysis.initial import flight_state, trim_axis
    r.check_keys(ini, INITIAL_KEYS, "initial")
    for key in ("mach", "altitude"):
        if key not in ini:
            r.fail(f"initial.{key}", "missing")
    mach = _quantity(r, ini["mach"], "-", "initial.mach")
    alt = _quantity(r, ini["altitude"], "ft", "initial.altitude")
    ranges = model.vehicle.ranges
    for key, v, rng in (("mach", mach, ranges.get("mach")), ("altitude", alt, ranges.get("altitude_ft"))):
        if rng and not (rng[0] <= v <= rng[1]):
            r.fail(f"initial.{key}", f"{v:g} is outside the model's range {rng[0]:g}..{rng[1]:g}"
                   + (" ft" if key == "altitude" else ""))
    ang = {k: _quantity(r, ini[k], "rad", f"initial.{k}") for k in ANGLES if k in ini}
    weight = _quantity(r, ini["weight"], "lbf", "initial.weight") if "weight" in ini else None
    wr = ranges.get("weight_lbf")
    if weight is not None and wr and not (wr[0] <= weight <= wr[1]):
        r.fail("initial.weight", f"{weight:g} lbf is outside the model's range {wr[0]:g}..{wr[1]:g} lbf")
    info = {"mach": mach, "altitude_ft": alt, **{f"{k}_deg": float(np.degrees(v)) for k, v in ang.items()},
            "weight_lbf": weight}
    u0 = np.zeros(len(model.controls))
    if "trim" in ini:
        from ..analysis.trim import TrimError, make_spec, solve_trim
        mode = ini["trim"]
        extra = set(ang) - {"gamma"}
        if extra:
            r.fail("initial.trim", f"a trim finds {', '.join(sorted(extra))} itself; "
                   "give mach, altitude, weight, gamma")
        try:
            spec = make_spec(model, mode, mach=mach, altitude_ft=alt, weight_lbf=weight,
                             gamma_rad=ang.get("gamma", 0.0))
            res = solve_trim(model, spec, params=params)
        except TrimError as exc:
            r.fail("initial.trim", f"no trim at Mach {mach:g}, {alt:,.0f} ft: {exc}")
        except GHVInputError as exc:
            r.fail("initial.trim", str(exc))
        x0, u0 = res.x.copy(), res.u.copy()
        info.update({"trim": mode, "trim_alpha_deg": float(np.degrees(res.output("alpha")))})
    else:
        x0 = flight_state(model, mach, alt, ang.get("alpha", 0.0), ang.get("gamma", 0.0),
                          ang.get("heading", np.pi / 2), ang.get("beta", 0.0), ang.get("bank", 0.0), weight,
                          ang.get("latitude", 0.0), ang.get("longitude", 0.0))
    for name, entry in r.table(ini.get("controls", {}), "initial.controls").items():
        key = f"initial.controls.{name}"
        if name not in model.controls:
            r.fail(key, f"{model.name} has no control {name!r}; valid: {', '.join(model.controls.names)}")
        s = model.controls[name]
        v = _quantity(r, entry, s.unit, key)
        if not (s.lower <= v <= s.upper):
            r.fail(key, f"outside the control's range {s.lower:g}..{s.upper:g} {s.unit}")
        u0[model.controls.index(name)] = v
    pitch_trim = ini.get("pitch_trim", False)
    if not isinstance(pitch_trim, bool):
        r.fail("initial.pitch_trim", f"expected true or false, got {pitch_trim!r}")
    if pitch_trim:
        try:
            u0 = trim_axis(model, x0, u0, params, "pitch")
        except GHVInputError as exc:
            r.fail("initial.pitch_trim", str(exc))
        info["pitch_trim"] = True
    return x0, u0, info


def _input(r, model, name, entry):
    key = f"inputs.{name}"
    r.check_keys(entry, {"signal"} | {k for v in SIGNAL_KEYS.values() for k in v}, key)
    kind = entry.get("signal")
    if kind not in SIGNAL_KEYS:
        r.fail(f"{key}.signal", f"{kind!r} is not one of {', '.join(SIGNAL_KEYS)}")
    extra = set(entry) - SIGNAL_KEYS[kind] - {"signal"}
    if extra:
        valid = ", ".join(sorted(SIGNAL_KEYS[kind]))
        r.fail(f"{key}.{sorted(extra)[0]}", f"not a parameter of a {kind!r} signal ({valid})")
    if name in model.controls:
        spread, unit = {name: 1.0}, model.controls[name].unit
    elif name in model.vehicle.control_axes:
        spread, unit = axis_map(model, name), "rad"
    else:
        r.fail(key, f"{model.name} has no control or control axis {name!r}; valid: "
               f"{', '.join(list(model.controls.names) + list(model.vehicle.control_axes))}")
    kw = {}
    for k in SIGNAL_KEYS[kind]:
        if k not in entry and k != "start":
            r.fail(f"{key}.{k}", "missing")
    if kind == "constant":
        kw["value"] = _quantity(r, entry["value"], unit, f"{key}.value")
    elif kind == "table":
        times = _quantity(r, entry["times"], "s", f"{key}.times", allow_list=True)
        values = _quantity(r, entry["values"], unit, f"{key}.values", allow_list=True)
        if not isinstance(times, list) or not isinstance(values, list):
            r.fail(key, "times and values must be lists")
        kw = {"times_s": tuple(times), "values": tuple(values)}
    else:
        kw["amplitude"] = _quantity(r, entry["amplitude"], unit, f"{key}.amplitude")
        kw["start_s"] = _quantity(r, entry["start"], "s", f"{key}.start") if "start" in entry else 0.0
        if "pulse" in SIGNAL_KEYS[kind]:
            kw["pulse_s"] = _quantity(r, entry["pulse"], "s", f"{key}.pulse", positive=True)
    try:
        base = sig.make_signal(kind, **kw)
    except GHVInputError as exc:
        r.fail(key, str(exc))
    out = {}
    for control, w in spread.items():
        out[control] = base if w == 1.0 else _Scaled(base, w)
    return out


@dataclass(frozen=True)
class _Scaled(sig.InputSignal):
    base: sig.InputSignal
    factor: float

    def expr(self, t):
        return self.factor * self.base.expr(t)

    @property
    def breakpoints(self):
        return self.base.breakpoints


def _controller(r, model, ct, key, x0, u0, params):
    """A ``[[controller]]`` table: its ``type`` looked up in the registry, each parameter read as
    the controller declares it (kind, library unit, required), the controller built by the class."""
    from .. import control  # noqa: F401  (the built-in controllers register themselves)
    kind = ct.get("type")
    if kind not in CONTROLLERS:
        r.fail(f"{key}.type", f"{kind!r} is not one of {', '.join(CONTROLLERS)}")
    cls = CONTROLLERS[kind]
    r.check_keys(ct, {p.name for p in cls.parameters} | {"type"}, key)
    values, file_key = {}, {}
    for prm in cls.parameters:
        k = f"{key}.{prm.name}"
        arg = prm.argument or prm.name
        file_key[arg] = prm.name
        if prm.name not in ct:
            if prm.required:
                example = ' (e.g. { value = 3, unit = "deg" })' if prm.kind == "quantity" and prm.unit == "rad" else ""
                r.fail(k, "missing" + example)
            continue
        v = ct[prm.name]
        if prm.kind == "quantity":
            values[arg] = _quantity(r, v, prm.unit, k)
        elif prm.kind == "numbers":
            values[arg] = [r.number(e, k) for e in _list(r, v, k)]
        elif prm.kind == "names":
            names = _list(r, v, k)
            bad = [e for e in names if not isinstance(e, str)]
            if bad:
                r.fail(k, f"expected names (strings), got {bad[0]!r}")
            values[arg] = names
        else:
            if v not in prm.choices:
                r.fail(k, f"{v!r} is not one of {', '.join(prm.choices)}")
            values[arg] = v
    try:
        return cls.from_parameters(model, x0, u0, params, **values)
    except ProblemFileError:
        raise
    except GHVInputError as exc:
        field, sep, reason = str(exc).partition(": ")     # "kp: ..." is reported at controller[i].kp
        if sep and field in file_key:
            r.fail(f"{key}.{file_key[field]}", reason)
        r.fail(key, str(exc))


def _list(r, v, key):
    if not isinstance(v, list) or not v:
        r.fail(key, f"expected a non-empty list, got {v!r}")
    return v


def _integrator(r, it, duration):
    r.check_keys(it, INTEGRATOR_KEYS, "integrator")
    out = {}
    method = it.get("method", "rk4")
    if method not in ("rk4", "cvodes"):
        r.fail("integrator.method", f"{method!r} is not one of rk4, cvodes")
    out["method"] = method
    if "step" in it:
        out["dt_s"] = _quantity(r, it["step"], "s", "integrator.step", positive=True)
    if "output_step" in it:
        out["output_dt_s"] = _quantity(r, it["output_step"], "s", "integrator.output_step", positive=True)
    for k in ("rtol", "atol"):
        if k in it:
            v = r.number(it[k], f"integrator.{k}")
            if v <= 0:
                r.fail(f"integrator.{k}", f"must be positive, got {v!r}")
            out[k] = v
    if "lmm" in it:
        if it["lmm"] not in ("bdf", "adams"):
            r.fail("integrator.lmm", f"{it['lmm']!r} is not one of bdf, adams")
        out["lmm"] = it["lmm"]
    if "compile" in it:
        if it["compile"] not in (True, False, "auto"):
            r.fail("integrator.compile", f"expected true, false or \"auto\", got {it['compile']!r}")
        out["compile"] = it["compile"]
    step = out.get("output_dt_s") if method == "cvodes" else out.get("dt_s", 0.01)
    step = step or out.get("dt_s", 0.01)
    n = duration / step
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        r.fail("scenario.duration", f"{duration:g} s is not a whole number of steps of {step:g} s")
    if n > 5_000_000:
        r.fail("scenario.duration", f"{n:,.0f} steps: more than a scenario may take (5,000,000)")
    return out
