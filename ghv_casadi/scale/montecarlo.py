"""Monte Carlo dispersions of a trim and its modes, or of an optimal trajectory, on Dask or serially.

A Monte Carlo file (TOML, the conventions of the problem and scenario files: every dimensioned value
with its unit, unknown keys refused, errors naming file and key) studies either a trim::

    [montecarlo]
    name = "montecarlo_m6_trim"
    model = "ghv"                        # the vehicle ('vehicle', its former name, still works)
    options = { eom = "flat" }           # the vehicle builder's options
    samples = 200
    seed = 20261215

    [condition]                          # the trim every sample solves
    mode = "level"
    mach = 6
    altitude = { value = 80000, unit = "ft" }
    weight = { value = 250000, unit = "lbf" }

    [dispersions]                        # about the nominal: a model parameter, or the weight
    CL_scale = { distribution = "normal", sigma = 0.05 }          # factor on the total C_L
    CD_scale_hypersonic = { distribution = "normal", sigma = 0.1 } # on C_D where the hypersonic fits act
    Cm_offset = { distribution = "uniform", half_width = 0.002 }  # added to C_m
    density_scale = { distribution = "normal", sigma = 0.05 }
    xcg_offset = { distribution = "normal", sigma = { value = 0.5, unit = "ft" } }
    weight = { distribution = "normal", sigma = { value = 5000, unit = "lbf" } }

or an optimal trajectory: ``problem = "reentry.toml"`` (a problem file) in ``[montecarlo]`` instead
of ``model``, ``options`` and ``[condition]``; or, with a ``[flight]`` table as well (``guidance =
"tvlqr"`` or ``"none"``, ``schedule = "time"`` or ``"energy"``, ``altitude = "geometric"`` or
``"density"``, ``step = { value = 0.01, unit = "s" }``), that problem's nominal plan flown
in 6-DOF by each dispersed vehicle (:mod:`.flown`; the names add the 6-DOF's wind and the
initial-state errors ``initial_altitude``, ``initial_airspeed``, ``initial_gamma``, ``initial_heading``).

The names are the model's parameters (the GHV's: ``xcg_offset``; the multiplicative factors
``CL_scale`` ... ``Cn_scale`` and the additive offsets ``CL_offset`` ... ``Cn_offset`` on the totals in
every Mach regime, and ``CL_scale_subsonic`` ... ``Cn_scale_hypersonic``, ``CL_offset_subsonic`` ...
``Cn_offset_hypersonic`` in one regime, blended with the database's regime weights; ``density_scale``,
``inertia_scale``), or ``weight``.  A ``normal`` dispersion is N(nominal, sigma^2), a ``uniform``
one U(nominal - half_width, nominal + half_width).  The nominal of a trajectory's parameter is its
first phase's value (the drawn shift is applied to every phase); its weight is the first phase's
fixed initial weight.

Sample k draws its values from ``numpy.random.default_rng(SeedSequence(seed).spawn(samples)[k])``,
in the dispersions' sorted order: a sample's values depend on the seed and its index only.
``same_draws_as = "montecarlo_flown_ascent.toml"`` in ``[montecarlo]`` (instead of ``seed`` and
``[dispersions]``) draws the samples of that study (its seed and all its dispersions, in the same
order) and applies those the problem can take: the same dispersed vehicles, solved instead of flown.

* **Trim**: each sample's trim is warm-started from the nominal trim (which every worker solves the
  same way).  Outputs: the drawn values, the trim's status, alpha, the surfaces and the throttle,
  the least-damped eigenvalue of the short period, the phugoid and the Dutch roll
  (``*_max_real_1_s``), with the phugoid's frequency and damping.
* **Trajectory**: the nominal problem is solved once, with its mesh refinement
  (:func:`ghv_casadi.optimal_control.driver.run`), on the client; every sample is then solved on the
  nominal's final mesh by one NLP a worker (the drawn values are its parameters and bounds: built
  and compiled once, :meth:`~ghv_casadi.optimal_control.nlp.CollocationNLP.solve`), started from the
  nominal solution (IPOPT's primal start).  A sample has ``max_iter`` IPOPT iterations over all its
  starts (the file's ``montecarlo.max_iter``, default :data:`MAX_ITER`), at most
  :data:`FIRST_SHARE` of them a solve; one that does not converge from the nominal's point is
  solved again from the nominal's point and multipliers (IPOPT's warm start), then, with what is
  left, by continuation: its drawn values
  reached from the nominal in ``montecarlo.continuation`` equal steps (default :data:`CONTINUATION`;
  0 turns it off), each
  started from the last (:func:`solve_sample`).  Outputs: the drawn values, the status, the start
  that converged, IPOPT's status, the iterations (all solves together), the continuation steps
  (0: none) and the solve time, the objective, the final time, the fuel used
  (models with a weight state), the final states, the peak of every output with an upper path
  bound (not the equalities) and the largest mesh-interval error of the sample's solution (it says
  whether the nominal mesh still resolves the dispersed trajectory).  A sample that converges
  neither way is ``failed``, with IPOPT's status: counted, not dropped.  A draw outside what
  the model represents (a weight below the empty weight, a parameter outside its range) is
  ``invalid``, with the reason, for trims and trajectories alike: not clipped, not solved.  Each
  sample is a local optimum reached from the nominal's solution; a cold start may find another.

* **Flight**: see :mod:`.flown`; two samples a task by default (each worker solves the nominal plan
  and builds its closed loop once).

A result never depends on the worker count or the order of completion (tested bit for bit).
"""
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..core.interrupt import Interrupted
from ..core.progress import ProgressEvent, reporter
from ..errors import GHVInputError
from ..physics.eom.rigid_body import is_rigid_body
from .dispersions import draw, invalid_draw  # noqa: F401  (their home was here)
from .results import Parts, Progress
from .runner import run_tasks

DISTRIBUTIONS = ("normal", "uniform")
MODE_FAMILIES = {"short_period": "short period", "phugoid": "phugoid", "dutch_roll": "Dutch roll"}
#: IPOPT iterations a trajectory sample may take, over all its starts, before it is counted as failed
MAX_ITER = 150
#: the share of a sample's iterations one of its solves may take
FIRST_SHARE = 2 / 3
#: steps from the nominal to the drawn values when a trajectory sample fails from the nominal (0: none)
CONTINUATION = 2
_NOMINAL = {}
_PROBLEMS = {}


# ------------------------------------------------------------------------------------------ trims
def _nominal_trim(task):
    from ..analysis.trim import make_spec, solve_trim
    from ..vehicles import build_cached
    key = (task["vehicle"], task["options"], json.dumps(task["condition"], sort_keys=True))
    if key not in _NOMINAL:
        model = build_cached(task["vehicle"], task["options"])
        c = task["condition"]
        spec = make_spec(model, c["mode"], mach=c["mach"], altitude_ft=c["altitude_ft"], weight_lbf=c["weight_lbf"])
        _NOMINAL[key] = (model, solve_trim(model, spec))
    return _NOMINAL[key]


def _trim_samples(task):
    """Worker side: the trims of one task's samples -> (task index, rows)."""
    from ..analysis.linearize import linearize
    from ..analysis.modes import modes
    from ..analysis.trim import make_spec, solve_trim
    model, nominal = _nominal_trim(task)
    c = task["condition"]
    rows = []
    for k, vals in task["samples"]:
        why = invalid_draw(model, vals)
        if why is not None:
            rows.append({"sample": k, **{f"drawn_{n}": v for n, v in vals.items()}, "status": "invalid",
                         "reason": why})
            continue
        p = model.default_params.copy()
        for name, v in vals.items():
            if name != "weight":
                p[model.params.index(name)] = v
        weight = vals.get("weight", c["weight_lbf"])
        spec = make_spec(model, c["mode"], mach=c["mach"], altitude_ft=c["altitude_ft"], weight_lbf=weight)
        r = solve_trim(model, spec, warm=nominal, params=p, raise_on_failure=False)
        alpha = model.outputs["alpha"]
        row = {"sample": k, **{f"drawn_{n}": v for n, v in vals.items()}, "status": "trimmed" if r.success else
               "failed", alpha.edge()[0]: alpha.to_edge(r.output("alpha")) if r.success else None,
               "iterations": r.iterations}
        for s in model.controls:           # the row as the Parquet file holds it: names with units, deg
            row[s.edge()[0]] = s.to_edge(r.control(s.name)) if r.success else None
        if r.success and is_rigid_body(model):
            ms = modes(linearize(r))
            for fam, prefix in MODE_FAMILIES.items():
                sel = [m for m in ms if m.name.startswith(prefix)]
                row[f"{fam}_max_real_1_s"] = float(max(m.eigenvalue.real for m in sel)) if sel else None
            ph = [m for m in ms if m.name.startswith("phugoid")]
            row["phugoid_frequency_rad_s"] = float(ph[0].natural_frequency_rad_s) if ph else None
            row["phugoid_damping"] = float(ph[0].damping_ratio) if ph else None
        rows.append(row)
    return task["index"], rows


# ------------------------------------------------------------------------------------------ trajectories
def trajectory_nominal(problem, names):
    """The nominal value of each dispersed name in a problem: the first phase's parameter (the
    vehicle's, where the phase has design margins), or its fixed initial weight [lbf]; raises
    :class:`GHVInputError` naming what does not fit."""
    first = problem.phases[0]
    out = {}
    for name in names:
        if name == "weight":
            lo, hi = first.initial.get("weight", (None, None))
            if lo is None or lo != hi:
                raise GHVInputError("dispersions.weight: the problem's first phase has no fixed initial weight")
            out[name] = float(lo)
            continue
        for ph in problem.phases:
            if name not in ph.model.params:
                raise GHVInputError(f"dispersions.{name}: not a parameter of phase {ph.name!r}'s model "
                                    f"{ph.model.name} ({', '.join(ph.model.params.names)}) nor weight")
        out[name] = float(first.flown_params[first.model.params.index(name)])
    return out


def perturbed_problem(problem, nominal, values):
    """``problem`` with each drawn value's shift from the nominal applied to every phase's
    parameter (and the first phase's initial weight).  A phase's design margins are dropped: the
    sample is the plan re-solved for the drawn vehicle, known (a margin stands for not knowing it);
    the problem's other margins (its bounds) stay."""
    phases = []
    for i, ph in enumerate(problem.phases):
        params = np.array(ph.flown_params, dtype=float)
        initial = dict(ph.initial)
        for name, v in values.items():
            shift = v - nominal[name]
            if name == "weight":
                if i == 0:
                    lo, hi = initial["weight"]
                    initial["weight"] = (lo + shift, hi + shift)
            else:
                params[ph.model.params.index(name)] += shift
        phases.append(replace(ph, params=params, initial=initial, vehicle_params=None))
    return replace(problem, phases=phases)


def invalid_problem(problem, names):
    """:func:`invalid_draw` of the dispersed ``names`` as every phase of a perturbed problem flies
    them (each phase's parameter; the first phase's initial weight), or None."""
    for i, ph in enumerate(problem.phases):
        values = {n: float(ph.params[ph.model.params.index(n)]) for n in names if n != "weight"}
        if i == 0 and "weight" in names:
            values["weight"] = ph.initial["weight"][0]
        why = invalid_draw(ph.model, values)
        if why is not None:
            return why
    return None


def trajectory_row(solution):
    """The trajectory outputs of a sample (see the module docstring), as the Parquet file holds
    them: names with units, angles in deg."""
    from ..core.signals import edge_name
    from ..optimal_control.mesh import interval_errors
    from ..optimal_control.solution import with_units
    o = solution.problem.objective
    last = solution.phases[-1]
    if o.kind == "final":
        m = solution.phases[o.phase].model
        sig = m.states[o.name]
        key, value = f"objective_{edge_name(sig)}", sig.to_edge(solution.objective)
    elif o.kind == "final_time":
        key, value = "objective_final_time_s", solution.objective
    else:
        key, value = f"objective_integral_{o.name}", solution.objective
    row = {key: value, "final_time_s": solution.final_time_s, **solution.fuel_used(),
           **{f"final_{k}": v for k, v in with_units(last.model.states, solution.final_state()).items()}}
    peaks = {}
    for ps in solution.phases:
        names = [n for n, (lo, hi) in ps.phase.path.items() if np.isfinite(hi) and lo < hi]     # not equalities
        if names:
            y = ps.dense(4)[3]
            for n in names:
                v = float(np.max(y[ps.model.outputs.index(n)]))
                peaks[n] = max(peaks.get(n, -np.inf), v)
    for n, v in peaks.items():
        sig = solution.phases[-1].model.outputs[n]
        row[f"peak_{edge_name(sig)}"] = sig.to_edge(v)
    row["max_interval_error"] = max(float(interval_errors(ps).max()) for ps in solution.phases)
    return row


def _problem(task):
    """The nominal problem on its final mesh and its NLP, built once per worker (its per-point
    functions compiled with optimisation: every sample evaluates them)."""
    from ..optimal_control.derivatives import compile_level
    from ..optimal_control.nlp import CollocationNLP
    key = (task["problem"], json.dumps(task["meshes"]))
    if key not in _PROBLEMS:
        prob = task["loader"](task["problem"])
        phases = [replace(ph, mesh=np.asarray(mesh, float), intervals=len(mesh) - 1)
                  for ph, mesh in zip(prob.phases, task["meshes"])]
        prob = replace(prob, phases=phases)
        with compile_level("optimized"):
            _PROBLEMS[key] = (prob, CollocationNLP(prob))
    return _PROBLEMS[key]


def solve_sample(problem, nominal, values, w0, lam=None, max_iter=MAX_ITER, continuation=CONTINUATION, nlp=None,
                 first_iter=None):
    """The optimum of ``problem`` (on its mesh) with ``values`` drawn about ``nominal`` ->
    (solution or None, record).

    The sample's budget is ``max_iter`` IPOPT iterations over all its solves together, and one solve
    may take at most ``first_iter`` of them (default :data:`FIRST_SHARE` of the budget).  The starts
    are tried in turn until one converges or the budget is spent:

    1. ``nominal``: from the nominal's solution point ``w0`` (IPOPT's primal start);
    2. ``multipliers``: from ``w0`` with the nominal's multipliers ``lam`` = (lam_x, lam_g) on the
       same mesh (IPOPT's warm start; skipped when ``lam`` is None);
    3. ``continuation`` (when ``continuation`` >= 2): the values walked from the nominal to the drawn
       ones in ``continuation`` equal steps, each solve warm-started from the point and multipliers
       of the step before (the first from the nominal's).

    With the defaults (150, 100 a solve) a sample that the first start does not solve has 50
    iterations left for the second, and the continuation runs only when a direct start ends early
    (a failed restoration, a detected infeasibility): on the reentry it converted 4 samples of 200,
    each after 230-410 iterations of its own, which a budget of 150 no longer buys.

    On 40 reentry samples the first two each failed on samples the other solved (6 and 7 of 40), so
    one is tried after the other.  Every start ends on the drawn problem itself, so a result is that
    problem's optimum.  Every solve is one of ``nlp`` (default: built here), the NLP of ``problem``,
    whose parameters and bounds take each step's values: nothing is rebuilt between starts or
    samples.  ``record``: ``start`` (the one that converged, or the last tried), ``solver_status``
    (IPOPT's last), ``iterations`` (of every solve together) and ``continuation_steps`` (0 unless
    the continuation ran).
    """
    from ..optimal_control.nlp import CollocationNLP, OCPError
    nlp = CollocationNLP(problem) if nlp is None else nlp
    first_iter = max(1, int(np.ceil(FIRST_SHARE * max_iter))) if first_iter is None else first_iter
    plans = [("nominal", [1.0], False)] + ([("multipliers", [1.0], True)] if lam is not None else []) + \
        ([("continuation", [(j + 1) / continuation for j in range(continuation)], True)] if continuation >= 2 else [])
    iterations, status = 0, "not run"
    for start, fractions, with_lam in plans:
        w, mult, sol = np.asarray(w0), lam if with_lam else None, None
        for frac in fractions:
            left = min(max_iter - iterations, first_iter)
            if left < 1:
                sol = None
                break
            step = values if frac == 1.0 else {n: nominal[n] + frac * (v - nominal[n]) for n, v in values.items()}
            try:
                sol = nlp.solve(w, max_iter=left, lam=mult, problem=perturbed_problem(problem, nominal, step))
            except OCPError as exc:
                iterations, status, sol = iterations + exc.report["iterations"], exc.report["status"], None
                break
            iterations, status, w, mult = iterations + sol.iterations, sol.status, sol.w, sol.lam if with_lam else None
        record = {"start": start, "solver_status": status, "iterations": iterations,
                  "continuation_steps": len(fractions) if start == "continuation" else 0}
        if sol is not None:
            return sol, record
        if iterations >= max_iter:
            break
    return None, record


def _trajectory_samples(task):
    """Worker side: the optimal trajectories of one task's samples -> (task index, rows)."""
    problem, nlp = _problem(task)
    rows = []
    for k, vals in task["samples"]:
        row = {"sample": k, **{f"drawn_{n}": v for n, v in vals.items()}}
        why = invalid_problem(perturbed_problem(problem, task["nominal"], vals), vals)
        if why is not None:
            row.update(status="invalid", reason=why)
            rows.append(row)
            continue
        t0 = time.perf_counter()
        sol, record = solve_sample(problem, task["nominal"], vals, task["w0"], task["lam"], task["max_iter"],
                                   task["continuation"], nlp)
        row.update(status="failed" if sol is None else "converged", **record, solve_s=time.perf_counter() - t0,
                   **({} if sol is None else trajectory_row(sol)))
        rows.append(row)
    return task["index"], rows


# ------------------------------------------------------------------------------------------ the run
def run_montecarlo(mc, workers=None, scheduler=None, per_task=None, progress=True, out=None, resume=False,
                   nominal_solution=None):
    """Run a :class:`MonteCarlo` -> (rows in sample order, stats).

    ``per_task`` samples go to a task (default 10 trims, 1 trajectory).  ``out``: a Parquet file, its
    parts written as tasks finish (:class:`.results.Parts`); ``resume``: run only the tasks with no
    part.  Trajectories: ``nominal_solution`` (a :class:`~ghv_casadi.optimal_control.driver.RunResult`)
    skips the nominal solve; ``mc.max_iter`` bounds each sample's IPOPT iterations (all its starts).
    ``stats``: samples, tasks, run_tasks, wall_s, samples_per_s, succeeded (the count that trimmed, converged
    or, a flight, completed), invalid (and for trajectories nominal_s, the nominal's objective and mesh;
    for flights :func:`~ghv_casadi.scale.flown.flight_statistics`'s, with ``inside_limits``, the count
    completed inside the corridor and the heating limit).
    """
    trajectory = mc.kind == "trajectory"
    per_task = per_task or (1 if trajectory else 2 if mc.kind == "flight" else 10)
    stats = {}
    tasks_total = -(-mc.samples // per_task)
    parts = Parts(out, resume, mc.fingerprint(per_task), tasks_total)    # refused before any work
    if mc.kind == "flight":
        from .flown import flight_dispersible, flight_samples
        known = flight_dispersible(mc.loader(mc.problem))
        nominal = {n: known[n][0] for n in mc.dispersions}
        base = {"problem": mc.problem, "loader": mc.loader, **mc.flight}
        fn = flight_samples
    elif trajectory:
        from ..optimal_control.driver import run
        problem = mc.loader(mc.problem)
        nominal = trajectory_nominal(problem, mc.dispersions)
        t0 = time.perf_counter()
        if nominal_solution is None:
            reporter(progress)(ProgressEvent("stage", f"  nominal: solving {mc.problem} with its mesh refinement"))
            from ..optimal_control.derivatives import compile_level
            with compile_level("optimized"):             # the samples' NLPs use the same build
                nominal_solution = run(problem)
        sol = nominal_solution.solution
        stats.update(nominal_s=time.perf_counter() - t0, nominal=trajectory_row(sol),
                     nominal_intervals=[ph.intervals for ph in sol.problem.phases])
        base = {"problem": mc.problem, "loader": mc.loader, "nominal": nominal, "w0": np.asarray(sol.w),
                "lam": sol.lam, "max_iter": mc.max_iter, "continuation": mc.continuation,
                "meshes": [np.asarray(ps.transcription.mesh, float).tolist() for ps in sol.phases]}
        fn = _trajectory_samples
    else:
        from ..vehicles import build_cached
        model = build_cached(mc.vehicle, mc.options)
        nominal = {n: (mc.condition["weight_lbf"] if n == "weight" else
                       float(model.default_params[model.params.index(n)])) for n in mc.dispersions}
        base = {"vehicle": mc.vehicle, "options": json.dumps(mc.options, sort_keys=True), "condition": mc.condition}
        fn = _trim_samples
    drawn = draw(mc.dispersions, nominal, mc.samples, mc.seed, mc.drawn_only)
    tasks = []
    for i, k0 in enumerate(range(0, mc.samples, per_task)):
        if i not in parts.done:
            ks = range(k0, min(k0 + per_task, mc.samples))
            tasks.append((i, {**base, "index": i, "samples": [(k, drawn[k]) for k in ks]}))
    t0 = time.perf_counter()
    bar = Progress(mc.samples, "samples", already=len(parts.rows()), enabled=progress)
    try:
        for _, (i, rows) in run_tasks(fn, tasks, workers, scheduler):
            parts.write(i, rows, list(dict.fromkeys(k for r in rows for k in r)))
            bar.add(len(rows))
    except Interrupted as exc:
        bar.close()
        raise parts.interrupted(exc, tasks_total) from None
    bar.close()
    rows = parts.rows()
    wall = time.perf_counter() - t0
    ran = sum(len(t["samples"]) for _, t in tasks)
    ok = {"trajectory": "converged", "trim": "trimmed", "flight": "completed"}[mc.kind]
    stats.update(samples=mc.samples, tasks=tasks_total, run_tasks=len(tasks), wall_s=wall,
                 samples_per_s=ran / wall if wall > 0 else 0.0, succeeded=sum(r["status"] == ok for r in rows),
                 invalid=sum(r["status"] == "invalid" for r in rows))
    if mc.kind == "flight":
        from .flown import flight_statistics
        stats.update(flight_statistics(rows, mc.dispersions))
    parts.finish(mc.metadata())
    return rows, stats


def summarize(rows, columns=None):
    """``{column: {mean, std, min, p05, p95, max, n}}`` of every numeric column of ``rows`` but
    ``sample`` (the samples where the column has a number; ``std`` with ddof 1)."""
    columns = columns or list(dict.fromkeys(k for r in rows for k in r))
    out = {}
    for c in columns:
        v = np.array([r[c] for r in rows if isinstance(r.get(c), (int, float)) and not isinstance(r.get(c), bool)],
                     float)
        if c != "sample" and v.size:
            out[c] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                      "min": float(v.min()), "p05": float(np.percentile(v, 5)),
                      "p95": float(np.percentile(v, 95)), "max": float(v.max()), "n": int(v.size)}
    return out


class MonteCarlo:
    """A Monte Carlo study (read from a file by :func:`ghv_casadi.interface.montecarlo_file.load`).

    ``kind`` is ``'trim'`` (``vehicle``, ``options``, ``condition``), ``'trajectory'`` (``problem``:
    a problem file's path, and ``loader``: the function that reads it, which every worker calls) or
    ``'flight'`` (``problem`` and ``loader`` with ``flight = {'guidance': 'tvlqr' | 'none', 'dt_s': step}``:
    the nominal plan flown in 6-DOF by each dispersed vehicle, :mod:`.flown`).
    """

    def __init__(self, name, samples, seed, dispersions, vehicle=None, options=None, condition=None,
                 problem=None, loader=None, description="", path="", max_iter=MAX_ITER, continuation=CONTINUATION,
                 flight=None, drawn_only=None, same_draws_as=None):
        if (condition is None) == (problem is None):
            raise GHVInputError("montecarlo: give a trim condition or a trajectory problem")
        self.flight = None if flight is None else dict(flight)
        self.name, self.vehicle, self.options = name, vehicle, dict(options or {})
        self.samples, self.seed, self.condition = samples, seed, condition
        self.problem, self.loader, self.max_iter, self.continuation = problem, loader, max_iter, continuation
        self.dispersions, self.description, self.path = dispersions, description, path
        self.drawn_only, self.same_draws_as = dict(drawn_only or {}), same_draws_as

    @property
    def kind(self):
        """``'trim'``, ``'trajectory'`` (the optimum re-solved a sample) or ``'flight'`` (the nominal
        plan flown in 6-DOF a sample: :mod:`.flown`)."""
        return "trim" if self.condition is not None else "flight" if self.flight is not None else "trajectory"

    def fingerprint(self, per_task):
        """What produced a run's rows (:mod:`.results`): the study's file (its hash), the samples,
        seed and dispersions, the grouping into tasks, the vehicle or the problem (its hash), the
        package version.  A resume whose fingerprint differs is refused."""
        from .._version import __version__
        from .results import file_hash
        fp = {"command": "montecarlo", "package": __version__, "kind": self.kind, "montecarlo": self.name,
              "file_hash": file_hash(self.path) if self.path and Path(self.path).is_file() else None,
              "samples": self.samples, "seed": self.seed, "dispersions": self.dispersions, "per_task": per_task}
        if self.drawn_only:
            fp["drawn_only"] = self.drawn_only
        if self.kind == "trim":
            fp.update(vehicle=self.vehicle, vehicle_options=self.options, condition=self.condition)
        elif self.kind == "flight":
            fp.update(problem_hash=file_hash(self.problem) if Path(self.problem).is_file() else self.problem,
                      flight=self.flight)
        else:
            fp.update(problem_hash=file_hash(self.problem) if Path(self.problem).is_file() else self.problem,
                      max_iter=self.max_iter, continuation=self.continuation,
                      budget={"per": "sample", "first_share": FIRST_SHARE})   # it was per start before
        return fp

    def metadata(self):
        """What a result file records of the study."""
        out = {"montecarlo": self.name, "kind": self.kind, "file": self.path, "seed": self.seed,
               "samples": self.samples, "dispersions": self.dispersions, "units": "in the column names"}
        if self.same_draws_as:
            out.update(same_draws_as=self.same_draws_as, drawn_only=self.drawn_only)
        if self.kind == "trim":
            from ..vehicles import build_cached
            model = build_cached(self.vehicle, self.options)
            out.update(condition=self.condition, vehicle=self.vehicle, vehicle_options=self.options,
                       roles={role: [s.edge()[0] for s in model.controls.with_role(role)]
                              for role in ("surface", "throttle")})
        elif self.kind == "flight":
            problem = self.loader(self.problem)
            out.update(problem=self.problem, flight=self.flight,
                       corridor_psf=list(problem.corridor_psf) if problem.corridor_psf else None)
        else:
            out.update(problem=self.problem, max_iter=self.max_iter, continuation=self.continuation)
        return out
