"""Monte Carlo files (TOML), read into a :class:`~ghv_casadi.scale.montecarlo.MonteCarlo`: the schema
is in :mod:`ghv_casadi.scale.montecarlo`; the conventions (units, unknown keys, errors naming the file
and the key) are the problem files'."""

from ..errors import GHVInputError
from ..scale.montecarlo import CONTINUATION, DISTRIBUTIONS, MAX_ITER, MonteCarlo, trajectory_nominal
from . import problem_file, vehicle_spec
from .scenario_file import resolve  # the shipped Monte Carlo files sit in scenarios/ too
from .toml_reader import TomlReader


def load(path):
    """Read a Monte Carlo file -> :class:`MonteCarlo` (errors name the file and the key)."""
    path = resolve(path)
    r = TomlReader(path)
    doc = r.read()
    r.check_keys(doc, {"montecarlo", "condition", "dispersions", "flight"}, "")
    mc = r.table(doc.get("montecarlo") or r.fail("montecarlo", "missing"), "montecarlo")
    r.check_keys(mc, {"name", "description", "model", "vehicle", "options", "problem", "samples", "seed",
                      "max_iter", "continuation", "same_draws_as"}, "montecarlo")
    if not isinstance(mc.get("name"), str):
        r.fail("montecarlo.name", "missing (a string)")
    samples, seed = mc.get("samples"), mc.get("seed", 0)
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= 1_000_000:
        r.fail("montecarlo.samples", f"an integer in 1..1,000,000 is required, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        r.fail("montecarlo.seed", f"a non-negative integer is required, got {seed!r}")
    common = {"name": mc["name"], "samples": samples, "seed": seed, "description": mc.get("description", ""),
              "path": str(path)}
    if "problem" in mc:
        for key in ("model", "vehicle", "options", "condition"):
            if key in mc or key in doc:
                r.fail(f"montecarlo.{key}" if key != "condition" else key,
                       "not with montecarlo.problem (the problem file names its vehicle and conditions)")
        if not isinstance(mc["problem"], str):
            r.fail("montecarlo.problem", "a problem file's path or built-in name (a string) is required")
        try:
            problem_path = str(problem_file.resolve(mc["problem"]))
            problem = problem_file.load_problem(problem_path)
        except GHVInputError as exc:
            r.fail("montecarlo.problem", str(exc))
        if "flight" in doc:
            return _flight(r, doc, mc, problem, problem_path, common)
        models = [ph.model for ph in problem.phases]
        applies = lambda name: all(name in m.params for m in models)   # noqa: E731
        drawn_only = {}
        if "same_draws_as" in mc:
            disp, drawn_only, common = _same_draws(r, doc, mc, applies, common)
        else:
            disp = _dispersions(r, doc, models[0], applies)
        try:
            trajectory_nominal(problem, disp)
        except GHVInputError as exc:
            key, _, reason = str(exc).partition(": ")       # 'dispersions.NAME: why'
            r.fail(key, reason)
        max_iter = mc.get("max_iter", MAX_ITER)
        if isinstance(max_iter, bool) or not isinstance(max_iter, int) or not 1 <= max_iter <= 100_000:
            r.fail("montecarlo.max_iter", f"an integer in 1..100,000 is required, got {max_iter!r}")
        steps = mc.get("continuation", CONTINUATION)
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0 or steps == 1 or steps > 20:
            r.fail("montecarlo.continuation", f"0 (none) or an integer in 2..20 is required, got {steps!r}")
        return MonteCarlo(dispersions=disp, problem=problem_path, loader=problem_file.load_problem, max_iter=max_iter,
                          continuation=steps, drawn_only=drawn_only, **common)
    if "same_draws_as" in mc:
        r.fail("montecarlo.same_draws_as", "only for a trajectory study (montecarlo.problem, no [flight])")
    for key in ("max_iter", "continuation"):
        if key in mc:
            r.fail(f"montecarlo.{key}", "only for a trajectory (montecarlo.problem)")
    if "flight" in doc:
        r.fail("flight", "only with montecarlo.problem (the plan to fly)")
    if "vehicle" in mc:
        if "model" in mc:
            r.fail("montecarlo.vehicle", "the former name of montecarlo.model: give one of them")
        found, _ = vehicle_spec.deprecated(r, mc, {"vehicle": "model"}, "montecarlo")
        mc = {**mc, "model": found["model"]}
    model_key = "montecarlo.model" if "vehicle" not in mc else "montecarlo.vehicle"
    if not isinstance(mc.get("model"), str):
        r.fail(model_key, "missing (a vehicle name; or montecarlo.problem for a trajectory)")
    vehicle = vehicle_spec.model_name(mc["model"], r.path.parent)
    options = vehicle_spec.read_options(r, mc.get("options", {}), "montecarlo.options", r.path.parent)
    model = vehicle_spec.build(r, vehicle, options, model_key, options_key="montecarlo.options", cached=True)
    cond = r.table(doc.get("condition") or r.fail("condition", "missing (or montecarlo.problem for a trajectory)"),
                   "condition")
    r.check_keys(cond, {"mode", "mach", "altitude", "weight"}, "condition")
    for key in ("mach", "altitude", "weight"):
        if key not in cond:
            r.fail(f"condition.{key}", "missing")
    mach = r.number(cond["mach"], "condition.mach")
    alt = r.bound(cond["altitude"], "ft", "condition.altitude")[0]
    weight = r.bound(cond["weight"], "lbf", "condition.weight")[0]
    condition = {"mode": cond.get("mode", "level"), "mach": mach, "altitude_ft": alt, "weight_lbf": weight}
    ranges = model.vehicle.ranges        # outside the data is bad input, found before any work
    for key, value, name, unit in (("mach", mach, "condition.mach", ""),
                                   ("altitude_ft", alt, "condition.altitude", " ft"),
                                   ("weight_lbf", weight, "condition.weight", " lbf")):
        if key in ranges and not ranges[key][0] <= value <= ranges[key][1]:
            lo, hi = ranges[key]
            r.fail(name, f"{value:g}{unit} is outside the vehicle's valid range [{lo:g}, {hi:g}]{unit}")
    try:
        from ..analysis.trim import make_spec
        make_spec(model, condition["mode"], mach, alt, weight_lbf=weight)
    except GHVInputError as exc:
        r.fail("condition.mode", str(exc))
    disp = _dispersions(r, doc, model, lambda name: name in model.params)
    return MonteCarlo(dispersions=disp, vehicle=vehicle, options=options, condition=condition, **common)


def _same_draws(r, doc, mc, applies, common):
    """``montecarlo.same_draws_as``: another study's seed and dispersions -> (the dispersions this
    problem applies, those only drawn, ``common`` with that seed)."""
    key = "montecarlo.same_draws_as"
    for other in ("seed", "dispersions"):
        if other in (mc if other == "seed" else doc):
            r.fail("montecarlo.seed" if other == "seed" else "dispersions",
                   "not with montecarlo.same_draws_as (the seed and the dispersions are that study's)")
    name = mc["same_draws_as"]
    if not isinstance(name, str):
        r.fail(key, "a Monte Carlo file's path or built-in name (a string) is required")
    near = r.path.parent / name
    try:
        other = load(near if near.is_file() else name)
    except GHVInputError as exc:
        r.fail(key, str(exc))
    if other.same_draws_as:
        r.fail(key, f"{name} draws as another study itself: name that one")
    disp = {n: d for n, d in other.dispersions.items() if n == "weight" or applies(n)}
    if not disp:
        r.fail(key, f"none of {name}'s dispersions ({', '.join(other.dispersions)}) applies to the problem")
    drawn_only = {n: d for n, d in other.dispersions.items() if n not in disp}
    return disp, drawn_only, {**common, "seed": other.seed, "same_draws_as": other.path}


def _flight(r, doc, mc, problem, problem_path, common):
    """A flight study: ``[flight]`` (guidance, schedule, altitude, step) and the dispersions a flight
    can take (:func:`ghv_casadi.scale.flown.flight_dispersible`)."""
    from ..scale.flown import flight_dispersible
    from .flight_file import flight_options
    for key in ("max_iter", "continuation"):
        if key in mc:
            r.fail(f"montecarlo.{key}", "not for a flight (the plan is flown, not re-solved)")
    chosen = flight_options(r, doc)
    try:
        known = flight_dispersible(problem)
    except GHVInputError as exc:
        r.fail("montecarlo.problem", str(exc))
    disp = _dispersions(r, doc, None, lambda name: name in known, unit=lambda name: known[name][1],
                        valid=", ".join(known))
    if "weight" in disp and "weight" not in known:
        r.fail("dispersions.weight", "the problem's first phase has no fixed initial weight")
    return MonteCarlo(dispersions=disp, problem=problem_path, loader=problem_file.load_problem,
                      flight=chosen, **common)


def _dispersions(r, doc, model, known, unit=None, valid=None):
    """The ``[dispersions]`` table: ``{name: {'distribution': ..., 'sigma' or 'half_width': value}}``;
    ``known(name)``: whether a name (but the weight) can be dispersed; ``unit(name)``: its library unit
    (default the model parameter's); ``valid``: the names the error lists (default the model's)."""
    unit_of = unit or (lambda name: model.params[name].unit)
    disp = {}
    for name, entry in r.table(doc.get("dispersions") or r.fail("dispersions", "missing"), "dispersions").items():
        key = f"dispersions.{name}"
        if name != "weight" and not known(name):
            r.fail(key, f"not a parameter of {model.name} ({', '.join(model.params.names)}) nor weight"
                   if valid is None else f"not one of {valid}")
        r.check_keys(entry, {"distribution", "sigma", "half_width"}, key)
        dist = entry.get("distribution")
        if dist not in DISTRIBUTIONS:
            r.fail(f"{key}.distribution", f"{dist!r} is not one of {', '.join(DISTRIBUTIONS)}")
        width = "sigma" if dist == "normal" else "half_width"
        if width not in entry:
            r.fail(f"{key}.{width}", f"missing (a {dist} dispersion takes {width})")
        unit = "lbf" if name == "weight" else unit_of(name)
        raw = entry[width]
        v = r.number(raw, f"{key}.{width}") if unit == "-" and not isinstance(raw, dict) else \
            r.bound(raw if isinstance(raw, dict) else {"value": raw}, unit, f"{key}.{width}")[0]
        if not v >= 0:
            r.fail(f"{key}.{width}", f"must be >= 0, got {v!r}")
        disp[name] = {"distribution": dist, width: v}
    if not disp:
        r.fail("dispersions", "no dispersion given")
    return disp
