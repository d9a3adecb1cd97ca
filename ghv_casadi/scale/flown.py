"""A plan flown in 6-DOF under dispersions: does the trajectory survive a real vehicle with real errors?

The nominal plan (a problem file's optimum) is flown by the 6-DOF of its vehicle
(:class:`~ghv_casadi.optimal_control.flight.PlanFlight`: built once, its closed loop one graph and,
compiled, one build for every sample) with each sample's dispersed vehicle and start:

* the vehicle's parameters (aerodynamic scales and offsets per regime, density, c.g., inertia) and
  the 6-DOF's own steady wind (``wind_north``, ``wind_east``, ``wind_down`` [ft/s]; the vertical one
  fades to nothing at the ground: :func:`~ghv_casadi.physics.eom.rigid_body.steady_wind_ned`);
* the weight at the start (``weight``, about the plan's [lbf]);
* the initial-state errors (``initial_altitude`` [ft], ``initial_airspeed`` [ft/s],
  ``initial_gamma``, ``initial_heading`` [rad]; 0 nominal: offsets of the plan's first point).

The guidance is designed on the nominal point mass and does not know the dispersion; the lateral
SAS is designed on the nominal vehicle; the dynamic-inversion alpha hold inverts the flown model
itself (an idealisation: an inner loop with a perfect onboard model).  The draws are those of
:func:`ghv_casadi.scale.montecarlo.draw` (sample k's values depend on the seed and k only).

Per sample (:func:`flight_row`): whether the flight completes (and why not), the largest deviations
from the plan (altitude, Mach, dynamic pressure, flight-path angle) and those at the end, the
corridor (its extremes and the time outside it), the peak heating (and the time above the plan's
limit), the first surface saturation and the time at a surface limit, the fuel used.  A sample
*succeeds* when it completes inside the corridor.  Which dispersion drives the failures
(:func:`drivers`): the correlation of each drawn value with failing and with the largest altitude
deviation.  What propellant the flights need against what they carry (:func:`propellant_need`): a
linear fit of the completed flights' fuel on the draws, predicted for every sample.

:func:`fly_dispersed` runs the samples in this process (the library's and the benchmark's entry);
a Monte Carlo file with a ``[flight]`` table runs them on Dask (:func:`ghv_casadi.scale.montecarlo.run_montecarlo`,
``ghv montecarlo``): each worker solves the nominal plan (deterministically: the same optimum on
every worker) and builds its flight once.
"""
from dataclasses import dataclass

import numpy as np

from ..errors import GHVInputError
from .dispersions import draw, invalid_draw

_FLIGHTS = {}


@dataclass
class DispersedFlights:
    """The flights of :func:`fly_dispersed`: ``rows`` (:func:`flight_row`'s, a sample each, with
    ``sample`` and ``drawn_<name>``), ``fraction_completed``, ``fraction_succeeded`` (completed inside
    the problem's corridor and heating limit, where it has them; of the valid samples), ``drivers``
    (:func:`drivers`), when asked, ``traces``
    (``{sample: {'t_s', 'altitude_ft', 'mach', 'dynamic_pressure_psf'}}`` at the plan's samples), and
    ``propellant`` (:func:`propellant_need`; None on a glide)."""

    rows: list
    fraction_completed: float
    fraction_succeeded: float
    drivers: dict
    traces: dict = None
    propellant: dict = None


def _dispersible(model, params, weight_lbf):
    """``{name: (nominal, unit)}``: the 6-DOF ``model``'s parameters at ``params``, the weight at
    ``weight_lbf`` (None: not dispersible), the initial-state errors at 0."""
    from ..optimal_control.flight import INITIAL_ERRORS
    out = {n: (float(params[i]), model.params[n].unit) for i, n in enumerate(model.params.names)}
    if weight_lbf is not None:
        out["weight"] = (float(weight_lbf), "lbf")
    out.update({n: (0.0, unit) for n, unit in INITIAL_ERRORS.items()})
    return out


def dispersible(flight):
    """``{name: (nominal, unit)}`` of what a flight study can disperse: the 6-DOF's parameters at the
    plan's values, the weight (the plan's initial weight), the initial-state errors (0)."""
    return _dispersible(flight.model, flight.params, flight.plan_weight_lbf)


def flight_dispersible(problem):
    """:func:`dispersible` from a problem file's problem, before anything is solved: the 6-DOF that
    flies its plans (:func:`ghv_casadi.vehicles.flight_model_for`), its parameters at the first
    phase's vehicle's values (by name, without the plan's design margins; the 6-DOF's own at their
    defaults), the first phase's fixed initial weight, the initial-state errors."""
    from ..optimal_control.flight import flight_params
    from ..vehicles import flight_model_for
    first = problem.phases[0]
    m = flight_model_for(first.model)
    lo, hi = first.initial.get("weight", (None, None))
    return _dispersible(m, flight_params(m, first.model, first.flown_params),
                        lo if lo is not None and lo == hi else None)


def check_dispersions(flight, dispersions):
    """Refuse a name ``flight`` cannot disperse (:func:`dispersible`), naming the valid ones."""
    known = dispersible(flight)
    for name in dispersions:
        if name not in known:
            raise GHVInputError(f"dispersions.{name}: not a parameter of {flight.model.name}, the weight or an "
                                f"initial-state error ({', '.join(known)})")
    return {n: known[n][0] for n in dispersions}


def fly_sample(flight, values):
    """Fly ``flight`` (a :class:`~ghv_casadi.optimal_control.flight.PlanFlight`) with ``values`` (``{name:
    drawn value}``, :func:`dispersible` names, internal units) -> (row, FlightCheck or None)."""
    from ..optimal_control.flight import INITIAL_ERRORS
    row = {f"drawn_{n}": v for n, v in values.items()}
    params = np.array(flight.params, float)
    m = flight.model
    for name, v in values.items():
        if name in m.params:
            params[m.params.index(name)] = v
    check = {n: v for n, v in values.items() if n in m.params or n == "weight"}
    why = invalid_draw(m, check)
    if why is not None:
        return {**row, "status": "invalid", "reason": why}, None
    weight_offset = values["weight"] - flight.plan_weight_lbf if "weight" in values else 0.0
    errors = {n: v for n, v in values.items() if n in INITIAL_ERRORS}
    try:
        chk = flight.fly(params, weight_offset, errors)
    except GHVInputError as exc:                  # no pitch balance at the dispersed start
        return {**row, "status": "invalid", "reason": str(exc)}, None
    return {**row, **flight_row(flight, chk)}, chk


def flight_row(flight, chk):
    """The outputs of one flown sample (see the module docstring), as a result file holds them: names
    with units, angles in deg."""
    sim = chk.simulation
    t = sim.t
    dtv = np.diff(t, append=t[-1])
    q = sim.output("dynamic_pressure")
    row = {"status": sim.status, "stop_reason": sim.stop_reason or "", "flown_s": float(sim.final_time_s),
           "plan_s": flight.plan_duration_s}
    d = chk.deviations
    row.update(max_altitude_deviation_ft=d["altitude"], max_mach_deviation=d["mach"],
               max_dynamic_pressure_deviation_psf=d["dynamic_pressure"],
               max_gamma_deviation_deg=float(np.degrees(d["gamma"])),
               final_altitude_deviation_ft=float(chk.flown["altitude"][-1] - chk.plan["altitude"][-1]),
               final_mach_deviation=float(chk.flown["mach"][-1] - chk.plan["mach"][-1]))
    c = chk.corridor
    if c:
        held = np.ones(len(q), bool) if chk.floor_held is None else chk.floor_held
        outside = ((q < c["lower_psf"]) & held) | (q > c["upper_psf"])     # the floor where the plan holds it
        row.update(min_dynamic_pressure_psf=c["min_psf"], max_dynamic_pressure_psf=c["max_psf"],
                   corridor_violation_s=float(np.sum(dtv[outside])), in_corridor=bool(c["inside"]))
    if "heating_rate" in flight.model.outputs:
        h = sim.output("heating_rate")
        row["peak_heating_rate_btu_ft2_s"] = float(np.max(h))
        limit = heating_limit(flight.solution.problem)
        if limit is not None:
            row["heating_violation_s"] = float(np.sum(dtv[h > limit]))
    row.update(first_saturation_s=chk.saturation_s, saturated_s=chk.saturated_time_s)     # None: never
    if "weight" in flight.model.states:
        w = sim.state("weight")
        row["fuel_used_lbf"] = float(w[0] - w[-1])
        empty = flight.model.states["weight"].lower
        if np.isfinite(empty) and empty > 0:
            row["propellant_aboard_lbf"] = float(w[0] - empty)
    row["succeeded"] = bool(sim.status == "completed" and row.get("in_corridor", True)
                            and not row.get("heating_violation_s", 0.0))
    return row


def heating_limit(problem):
    """The lowest upper path bound on ``heating_rate`` over a problem's phases (internal units), or None."""
    ups = [hi for ph in problem.phases for n, (lo, hi) in ph.path.items() if n == "heating_rate" and np.isfinite(hi)]
    return min(ups) if ups else None


def drivers(rows, names):
    """Which dispersion drives the failures: ``{'failure': {name: r}, 'altitude_deviation': {name: r}}``,
    the correlation of each drawn value with failing (1 for a sample that does not succeed) and with
    the largest altitude deviation, over the valid samples, largest magnitude first (NaN where a
    correlation is undefined: fewer than 3 samples, or no spread)."""
    valid = [r for r in rows if r.get("status") != "invalid"]
    out = {}
    for key, value in (("failure", lambda r: 0.0 if r["succeeded"] else 1.0),
                       ("altitude_deviation", lambda r: r["max_altitude_deviation_ft"])):
        y = np.array([value(r) for r in valid], float)
        corr = {}
        for name in sorted(names):
            v = np.array([r[f"drawn_{name}"] for r in valid], float)
            ok = len(valid) > 2 and np.std(v) > 0 and np.std(y) > 0 and np.all(np.isfinite(y))
            corr[name] = float(np.corrcoef(v, y)[0, 1]) if ok else float("nan")
        out[key] = dict(sorted(corr.items(), key=lambda kv: -abs(kv[1]) if np.isfinite(kv[1]) else 0.0))
    return out


def propellant_need(rows, names, quantile=0.95):
    """What propellant the dispersed flights need against what they carry: the fuel the completed
    flights used, fitted linearly on the drawn values (least squares: ``fuel = c0 + sum c_k x_k``),
    predicted for every valid sample (those that stopped included: extrapolated from the completed
    ones), against the propellant aboard at the start (``propellant_aboard_lbf``: start weight less the
    empty weight).  -> ``{'fitted': n, 'r2', 'residual_lbf' (rms of the fit), 'short_fraction' (of the
    valid samples, the predicted need above the propellant aboard), 'extra_for_quantile_lbf' (the
    propellant to add so that ``quantile`` of them have enough; <= 0: they already do), 'quantile',
    'per_unit' ({name: lbf a unit of the drawn value, library units}), 'per_sigma' ({name: lbf a
    standard deviation of the draws}, largest first)}``, or None for an unpowered plan
    or fewer completed flights than twice the dispersions and 5.  A linear fit: an estimate, which says
    how much of a shortfall is the reserve and how much the other failures."""
    valid = [r for r in rows if r.get("status") != "invalid" and "propellant_aboard_lbf" in r
             and np.isfinite(r.get("fuel_used_lbf", np.nan))]
    done = [r for r in valid if r["status"] == "completed"]
    names = sorted(names)
    if not valid or not done or max(r["fuel_used_lbf"] for r in valid) <= 0 or len(done) < max(5, 2 * len(names)):
        return None

    def design(rs):
        return np.column_stack([np.ones(len(rs))] + [[float(r[f"drawn_{n}"]) for r in rs] for n in names])

    y = np.array([r["fuel_used_lbf"] for r in done], float)
    Xd = design(done)
    coef, *_ = np.linalg.lstsq(Xd, y, rcond=None)
    fit = Xd @ coef
    ss = float(np.sum((y - np.mean(y)) ** 2))
    X = design(valid)
    short = X @ coef - np.array([r["propellant_aboard_lbf"] for r in valid], float)
    per_sigma = {n: float(c * np.std(X[:, k + 1])) for k, (n, c) in enumerate(zip(names, coef[1:]))}
    return {"fitted": len(done), "r2": 1.0 - float(np.sum((y - fit) ** 2)) / ss if ss > 0 else float("nan"),
            "residual_lbf": float(np.sqrt(np.mean((y - fit) ** 2))), "short_fraction": float(np.mean(short > 0)),
            "extra_for_quantile_lbf": float(np.quantile(short, quantile)), "quantile": float(quantile),
            "per_unit": {n: float(c) for n, c in zip(names, coef[1:])},
            "per_sigma": dict(sorted(per_sigma.items(), key=lambda kv: -abs(kv[1])))}


def fractions(rows):
    """(completed, succeeded) as fractions of the valid samples (NaN when none is valid)."""
    valid = [r for r in rows if r.get("status") != "invalid"]
    if not valid:
        return float("nan"), float("nan")
    return (float(np.mean([r["status"] == "completed" for r in valid])),
            float(np.mean([r["succeeded"] for r in valid])))


def flight_statistics(rows, names):
    """A flight study's figures from its rows: ``fraction_completed`` and ``fraction_succeeded``
    (:func:`fractions`), the counts ``completed`` and ``inside_limits`` (completed inside the corridor and
    the heating limit: a row's ``succeeded``), ``drivers`` (:func:`drivers`) and ``propellant``
    (:func:`propellant_need`)."""
    done, inside = fractions(rows)
    return {"fraction_completed": done, "fraction_succeeded": inside,
            "completed": sum(r.get("status") == "completed" for r in rows),
            "inside_limits": sum(bool(r.get("succeeded")) for r in rows),
            "drivers": drivers(rows, names), "propellant": propellant_need(rows, names)}


def fly_dispersed(solution, model, dispersions, samples, seed, guidance="tvlqr", dt_s=0.01, compile="auto",
                  progress=None, traces=False, schedule="time", altitude="geometric"):
    """Fly ``solution``'s plan with ``model`` (a 6-DOF of its vehicle) ``samples`` times under
    ``dispersions`` (``{name: {'distribution': 'normal', 'sigma': s} | {'distribution': 'uniform',
    'half_width': h}}`` in library units, :func:`dispersible` names) drawn from ``seed``, in this
    process -> :class:`DispersedFlights` (see the module docstring).  ``guidance``: ``'tvlqr'`` or
    None; ``compile``, ``schedule``, ``altitude``: as
    :class:`~ghv_casadi.optimal_control.flight.PlanFlight`'s; ``traces``: keep each flight's altitude,
    Mach and dynamic pressure at the plan's samples."""
    from ..optimal_control.flight import PlanFlight
    samples = int(samples)
    if not 1 <= samples <= 10000:
        raise GHVInputError(f"samples: must be 1..10,000, got {samples}")
    flight = PlanFlight(solution, model, dt_s=dt_s, guidance=guidance, compile=compile, schedule=schedule,
                        altitude=altitude)
    nominal = check_dispersions(flight, dispersions)
    rows, kept = [], {}
    for k, values in enumerate(draw(dispersions, nominal, samples, seed)):
        row, chk = fly_sample(flight, values)
        rows.append({"sample": k, **row})
        if traces and chk is not None:
            kept[k] = {"t_s": chk.t_s, "altitude_ft": chk.flown["altitude"], "mach": chk.flown["mach"],
                       "dynamic_pressure_psf": chk.flown["dynamic_pressure"]}
        if progress:
            progress(k + 1, samples)
    st = flight_statistics(rows, dispersions)
    return DispersedFlights(rows, st["fraction_completed"], st["fraction_succeeded"], st["drivers"],
                            kept if traces else None, st["propellant"])


# ------------------------------------------------------------------------------------------ on Dask
def nominal_flight(task):
    """The nominal plan solved (with its mesh refinement) and made ready to fly, once per process:
    ``task`` has ``problem`` (a problem file), ``loader`` (the function that reads it), ``guidance``,
    ``dt_s``, ``schedule`` and ``altitude`` (:class:`~ghv_casadi.optimal_control.flight.PlanFlight`'s).
    IPOPT is deterministic, so every worker flies the same plan."""
    key = (task["problem"], task["guidance"], task["dt_s"], task.get("schedule"), task.get("altitude"))
    if key not in _FLIGHTS:
        from ..optimal_control.driver import run
        from ..optimal_control.flight import PlanFlight
        from ..vehicles import flight_model_for
        sol = run(task["loader"](task["problem"])).solution
        _FLIGHTS[key] = PlanFlight(sol, flight_model_for(sol.phases[0].model), dt_s=task["dt_s"],
                                   guidance=None if task["guidance"] == "none" else task["guidance"],
                                   schedule=task.get("schedule", "time"), altitude=task.get("altitude", "geometric"))
    return _FLIGHTS[key]


def flight_samples(task):
    """Worker side: the flights of one task's samples -> (task index, rows)."""
    flight = nominal_flight(task)
    rows = [{"sample": k, **fly_sample(flight, vals)[0]} for k, vals in task["samples"]]
    return task["index"], rows
