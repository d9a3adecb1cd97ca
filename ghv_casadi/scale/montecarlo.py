"""Monte Carlo dispersions of a trim and its modes, on Dask or serially.

A Monte Carlo file (TOML, the conventions of the problem and scenario files: every dimensioned value
with its unit, unknown keys refused, errors naming file and key)::

    [montecarlo]
    name = "montecarlo_m6_trim"
    vehicle = "ghv"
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
    Cm_offset = { distribution = "uniform", half_width = 0.002 }  # added to C_m
    density_scale = { distribution = "normal", sigma = 0.05 }
    xcg_offset = { distribution = "normal", sigma = { value = 0.5, unit = "ft" } }
    weight = { distribution = "normal", sigma = { value = 5000, unit = "lbf" } }

The names are the model's parameters (the GHV's: ``xcg_offset`` and the dispersion factors
``CL_scale`` ... ``Cn_scale``, ``Cm_offset``, ``density_scale``, ``inertia_scale``), or ``weight``.
A ``normal`` dispersion is N(nominal, sigma^2), a ``uniform`` one U(nominal - half_width, nominal +
half_width).  The coefficient factors act on the totals, in every Mach regime alike.

Sample k draws its values from ``numpy.random.default_rng(SeedSequence(seed).spawn(samples)[k])``,
in the dispersions' sorted order: a sample's values depend on the seed and its index only.  Each
sample's trim is warm-started from the nominal trim (which every worker solves the same way), so
the results do not depend on the worker count or the order of completion.  Outputs per sample: the
drawn values, the trim's status, alpha, the surfaces and the throttle, and the least-damped
eigenvalue of the short period, the phugoid and the Dutch roll (``*_max_real_1_s``), with the
phugoid's frequency and damping.
"""
import json
import time

import numpy as np

from .runner import run_tasks

DISTRIBUTIONS = ("normal", "uniform")
MODE_FAMILIES = {"short_period": "short period", "phugoid": "phugoid", "dutch_roll": "Dutch roll"}
_NOMINAL = {}


def draw(dispersions, nominal, samples, seed):
    """``samples`` dicts of drawn values (see the module docstring)."""
    children = np.random.SeedSequence(seed).spawn(samples)
    out = []
    for child in children:
        rng = np.random.default_rng(child)
        vals = {}
        for name in sorted(dispersions):
            d = dispersions[name]
            if d["distribution"] == "normal":
                vals[name] = float(nominal[name] + d["sigma"] * rng.standard_normal())
            else:
                vals[name] = float(nominal[name] + d["half_width"] * (2 * rng.random() - 1))
        out.append(vals)
    return out


def _nominal_trim(task):
    from ..analysis.trim import make_spec, solve_trim
    from .sweep import _model
    key = (task["vehicle"], task["options"], json.dumps(task["condition"], sort_keys=True))
    if key not in _NOMINAL:
        model = _model(task["vehicle"], task["options"])
        c = task["condition"]
        spec = make_spec(model, c["mode"], mach=c["mach"], altitude_ft=c["altitude_ft"], weight_lbf=c["weight_lbf"])
        _NOMINAL[key] = (model, solve_trim(model, spec))
    return _NOMINAL[key]


def _samples_task(task):
    """Worker side: the samples of one task -> (task index, rows)."""
    from ..analysis.linearize import linearize
    from ..analysis.modes import modes
    from ..analysis.trim import control_key, make_spec, solve_trim
    model, nominal = _nominal_trim(task)
    c = task["condition"]
    rows = []
    for k, vals in task["samples"]:
        p = model.default_params.copy()
        for name, v in vals.items():
            if name != "weight":
                p[model.params.index(name)] = v
        weight = vals.get("weight", c["weight_lbf"])
        spec = make_spec(model, c["mode"], mach=c["mach"], altitude_ft=c["altitude_ft"], weight_lbf=weight)
        r = solve_trim(model, spec, warm=nominal, params=p, raise_on_failure=False)
        row = {"sample": k, **{f"drawn_{n}": v for n, v in vals.items()}, "status": "trimmed" if r.success else
               "failed", "alpha_deg": float(np.degrees(r.output("alpha"))) if r.success else None,
               "iterations": r.iterations}
        d = r.to_dict()
        for s in model.controls:
            row[control_key(s)] = d.get(control_key(s)) if r.success else None
        if r.success and "q0" in model.states:
            ms = modes(linearize(r))
            for fam, prefix in MODE_FAMILIES.items():
                sel = [m for m in ms if m.name.startswith(prefix)]
                row[f"{fam}_max_real_1_s"] = float(max(m.eigenvalue.real for m in sel)) if sel else None
            ph = [m for m in ms if m.name.startswith("phugoid")]
            row["phugoid_frequency_rad_s"] = float(ph[0].natural_frequency_rad_s) if ph else None
            row["phugoid_damping"] = float(ph[0].damping_ratio) if ph else None
        rows.append(row)
    return task["index"], rows


def run_montecarlo(mc, workers=None, scheduler=None, per_task=10, progress=True):
    """Run a :class:`MonteCarlo` -> (rows in sample order, stats)."""
    from .sweep import _model
    model = _model(mc.vehicle, json.dumps(mc.options, sort_keys=True))
    nominal = {n: (mc.condition["weight_lbf"] if n == "weight" else float(model.default_params[model.params.index(n)]))
               for n in mc.dispersions}
    drawn = draw(mc.dispersions, nominal, mc.samples, mc.seed)
    base = {"vehicle": mc.vehicle, "options": json.dumps(mc.options, sort_keys=True), "condition": mc.condition}
    tasks = []
    for i, k0 in enumerate(range(0, mc.samples, per_task)):
        tasks.append((i, {**base, "index": i, "samples": [(k, drawn[k]) for k in range(k0, min(k0 + per_task,
                                                                                                    mc.samples))]}))
    t0 = time.perf_counter()
    got, n = {}, 0
    import sys
    for _, (i, rows) in run_tasks(_samples_task, tasks, workers, scheduler):
        got[i] = rows
        n += len(rows)
        if progress:
            dt = time.perf_counter() - t0
            print(f"\r  {n}/{mc.samples} samples, {n / dt:,.1f}/s", end="", file=sys.stderr, flush=True)
    if progress:
        print(file=sys.stderr)
    rows = [r for i in sorted(got) for r in got[i]]
    wall = time.perf_counter() - t0
    return rows, {"samples": mc.samples, "tasks": len(tasks), "wall_s": wall, "samples_per_s": mc.samples / wall,
                  "trimmed": sum(r["status"] == "trimmed" for r in rows)}


class MonteCarlo:
    """A Monte Carlo study read from a file (:func:`load`)."""

    def __init__(self, name, vehicle, options, samples, seed, condition, dispersions, description="", path=""):
        self.name, self.vehicle, self.options = name, vehicle, dict(options)
        self.samples, self.seed, self.condition = samples, seed, condition
        self.dispersions, self.description, self.path = dispersions, description, path
