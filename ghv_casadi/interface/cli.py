"""The ``ghv`` command line.  No physics here: it parses, calls the library, and prints.

Every command works on any vehicle (``--vehicle NAME``, a built-in name or ``module:function`` or
``path/to/file.py:function``, see :mod:`ghv_casadi.vehicles`); what a vehicle is (its controls,
trim modes, validity ranges, corridor) is asked of its model.

Exit codes: 0 success; 2 bad input (one line naming the parameter and its valid range);
3 no trim exists at the condition, or the optimisation failed (the report is printed, no file is
written).
"""
import argparse
import json
import math
import os
import sys
from pathlib import Path

from .. import __version__
from ..core.signals import edge_unit
from ..errors import GHVInputError
from ..units import DEG, RAD2DEG, parse_length_ft

VEHICLE_OPTION_COMMANDS = ("aero", "model")
DESCRIPTION = ("Flight dynamics and optimal control of a vehicle as CasADi graphs: trim, exact linear models, "
               "sweeps and trajectory optimisation (the built-in vehicles: 'ghv signals --help'). Angles in degrees "
               "at the command line.")      # commands whose flags include the vehicle's controls


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise GHVInputError(message)


def _finite(name):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name}: {text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name}: must be finite, got {text!r}")
        return v
    return conv


def _in_range(name, value, lo, hi, unit=""):
    if not lo <= value <= hi:
        raise GHVInputError(f"--{name} = {value:g}{unit} is outside the valid range [{lo:g}, {hi:g}]{unit}")


def _check(vehicle, key, flag, value, unit=""):
    """``value`` against ``vehicle.ranges[key]`` (unchecked where the vehicle gives no range)."""
    if key in vehicle.ranges:
        _in_range(flag, value, *vehicle.ranges[key], unit)


# ----------------------------------------------------------------------------- the vehicle

def _vehicle_args(p, earth=True):
    from ..vehicles import DEFAULT_VEHICLE
    p.add_argument("--vehicle", default=DEFAULT_VEHICLE,
                   help=f"vehicle: a built-in name (default {DEFAULT_VEHICLE}; see 'ghv signals --help') or "
                        "module:function or path/to/file.py:function returning a Model")
    if earth:
        p.add_argument("--earth", choices=("flat", "spherical"), default=None,
                       help="equations of motion: flat Earth (the default) or spherical rotating Earth "
                            "(level/climb, heading east at the equator: includes the centrifugal relief)")
    p.add_argument("--residuals", choices=("remove", "keep"), default=None,
                   help="zero-deflection residuals of the control fits (the vehicle's 'residuals' option, where it "
                        "has one; default remove)")
    p.add_argument("--aero", metavar="FILE", default=None,
                   help="a coefficient file (e.g. written by 'ghv fit') as the aerodynamic database (the vehicle's "
                        "'aero' option file:FILE, where it has one)")
    _propulsion_arg(p)


def _propulsion_arg(p):
    p.add_argument("--propulsion", metavar="NAME", default=None,
                   help="engine model by name (the vehicle's 'propulsion' option, where it has one; the vehicle "
                        "lists its models when the name is not one of them)")


def _vehicle_options(args):
    """The builder options the user set (only those: a vehicle refuses options it does not take)."""
    opts = {}
    if getattr(args, "earth", None):
        opts["eom"] = args.earth
    if getattr(args, "eom", None):
        opts["eom"] = args.eom
    if getattr(args, "residuals", None):
        opts["residuals"] = args.residuals
    if getattr(args, "tables", False):
        opts["aero"] = "tables"
    if getattr(args, "aero", None):
        if getattr(args, "tables", False):
            raise GHVInputError("--aero: give a coefficient file or --tables, not both")
        if not Path(args.aero).is_file():
            raise GHVInputError(f"--aero: no file {args.aero!r}")
        opts["aero"] = f"file:{args.aero}"
    if getattr(args, "propulsion", None):
        opts["propulsion"] = {"model": args.propulsion}
    return opts


def _model(args):
    from ..vehicles import build
    return build(args.vehicle, **_vehicle_options(args))


def _flag(signal):
    return "--" + signal.name.replace("_", "-")


def _edge_units(signal):
    """(unit at the command line, factor from the library unit, lower, upper): deg for an angle."""
    f = RAD2DEG if signal.unit == "rad" else 1.0
    return ("deg" if signal.unit == "rad" else signal.unit), f, signal.lower * f, signal.upper * f


def _control_args(p, controls):
    """One flag a control (deg for an angle); not given: surfaces at 0, throttles at mid-range.  A
    control named like a flag the command already has (a point-mass model's ``alpha``: ``--alpha``)
    takes that flag's value (:func:`_controls_from_args`)."""
    g = p.add_argument_group("controls of the vehicle (not given: surfaces 0, throttles at mid-range)")
    for s in controls:
        if _flag(s) in p._option_string_actions:
            continue
        unit, _, lo, hi = _edge_units(s)
        g.add_argument(_flag(s), dest=f"control_{s.name}", type=_finite(s.name.replace("_", "-")), default=None,
                       metavar=unit.upper() if unit != "-" else "VALUE",
                       help=f"{s.description} [{unit}] ({lo:g} to {hi:g})")


def _controls_from_args(args, signals):
    """``{control: value in library units}`` from the control flags, each checked against its bounds."""
    values = {}
    for s in signals:
        v = getattr(args, f"control_{s.name}", getattr(args, s.name, None))
        if v is None:
            values[s.name] = 0.5 * (s.lower + s.upper) if s.role == "throttle" else 0.0
            continue
        unit, f, lo, hi = _edge_units(s)
        _in_range(s.name.replace("_", "-"), v, lo, hi, " deg" if unit == "deg" else "")
        values[s.name] = v / f
    return values


# ----------------------------------------------------------------------------- aero, model, signals

def cmd_aero(args, model):
    v = model.vehicle
    _check(v, "mach", "mach", args.mach)
    _check(v, "alpha_deg", "alpha", args.alpha, " deg")
    _check(v, "beta_deg", "beta", args.beta, " deg")
    surfaces = _controls_from_args(args, model.controls.with_role("surface"))
    coef = v.aero_coefficients(args.mach, args.alpha * DEG, args.beta * DEG, surfaces)
    title, options = v.aero_description()
    inputs = {"mach": args.mach, "alpha_deg": args.alpha, "beta_deg": args.beta,
              **{f"{k}_deg": val * RAD2DEG for k, val in surfaces.items()}}
    if args.json:
        print(json.dumps({**coef, "reference": title, "inputs": inputs, "options": options}, indent=2))
        return
    print(title)
    print("  " + ", ".join(f"{k} = {val:g}" for k, val in inputs.items()))
    for k, val in coef.items():
        print(f"  {k:<3} {val: .6f}")
    print("  options: " + ", ".join(f"{k}={val}" for k, val in options.items()
                                    if isinstance(val, (str, int, float, bool, tuple, list)) and len(str(val)) <= 40))


def cmd_model(args, model):
    from ..analysis.trim import control_key
    v = model.vehicle
    alt = parse_length_ft(args.alt, "--alt")
    _check(v, "mach", "mach", args.mach)
    _check(v, "altitude_ft", "alt", alt, " ft")
    _check(v, "alpha_deg", "alpha", args.alpha, " deg")
    _check(v, "beta_deg", "beta", args.beta, " deg")
    if args.weight is not None:
        _check(v, "weight_lbf", "weight", args.weight, " lbf")
    x = model.state_at(args.mach, alt, args.alpha * DEG, args.beta * DEG, args.weight)
    controls = _controls_from_args(args, model.controls)
    y = model.evaluate(x, model.control(controls))["y"]
    weight = y.get("weight", model.states.as_dict(x).get("weight"))
    shown = {control_key(s): controls[s.name] * _edge_units(s)[1] for s in model.controls}
    inputs = {"mach": args.mach, "altitude_ft": alt, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "weight_lbf": weight, **shown}
    edge = {s.name: edge_unit(s) for s in model.outputs}          # angles and rates in degrees
    shown_y = {k: val * edge[k][1] for k, val in y.items()}
    if args.json:
        units = {k: edge[k][0] for k in y}
        print(json.dumps({"inputs": inputs, "outputs": shown_y, "units": units, "options": model.info}, indent=2))
        return
    w = f", weight {weight:,.0f} lbf" if weight is not None else ""
    print(f"{v.name} ({model.name}) at Mach {args.mach:g}, {alt:,.0f} ft, alpha {args.alpha:g} deg, "
          f"beta {args.beta:g} deg{w} (wings level, gamma = 0)")
    print("  controls: " + ", ".join(f"{k} = {val:g}" for k, val in shown.items()))
    for s in model.outputs:
        print(f"  {s.name:<18} {shown_y[s.name]:>16.6g}  {edge[s.name][0]:<14} {s.description}")


def cmd_signals(args):
    model = _model(args)
    for table in (model.states, model.controls, model.params, model.outputs):
        print(f"{table.kind}s ({len(table)}):")
        print(table.describe() if len(table) else "  (none)")
        print()


# ----------------------------------------------------------------------------- trim, linearize, sweep

def _condition_args(p, sweep=False):
    if not sweep:
        p.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number")
        p.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 65kft, 20km (feet by default)")
    p.add_argument("--mode", default="level", help="trim mode: level (default), climb, turn, pullup, or another "
                                                   "the vehicle knows")
    p.add_argument("--gamma", type=_finite("gamma"), default=0.0, help="flight-path angle [deg] (climb mode)")
    p.add_argument("--bank", type=_finite("bank"), default=None, help="bank angle [deg] (turn mode)")
    p.add_argument("--turn-rate", type=_finite("turn-rate"), default=None, help="turn rate [deg/s] (turn mode)")
    p.add_argument("--load-factor", type=_finite("load-factor"), default=None, help="load factor (pullup mode)")
    p.add_argument("--weight", type=_finite("weight"), default=None,
                   help="weight [lbf] (default: the vehicle's)")
    _vehicle_args(p)
    p.add_argument("--objective", choices=("min_deflection", "min_fuel"), default="min_deflection",
                   help="picks among redundant controls (default min_deflection)")
    p.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def _check_condition(vehicle, args, mach, alt):
    _check(vehicle, "mach", "mach", mach)
    _check(vehicle, "altitude_ft", "alt", alt, " ft")
    if args.weight is not None:
        _check(vehicle, "weight_lbf", "weight", args.weight, " lbf")
    _check(vehicle, "gamma_deg", "gamma", args.gamma, " deg")
    if args.bank is not None:
        _check(vehicle, "bank_deg", "bank", args.bank, " deg")
    if args.turn_rate is not None:
        _check(vehicle, "turn_rate_deg_s", "turn-rate", args.turn_rate, " deg/s")
    if args.load_factor is not None:
        _check(vehicle, "load_factor", "load-factor", args.load_factor)


def _spec_options(args):
    return {"gamma_rad": args.gamma * DEG, "weight_lbf": args.weight, "objective": args.objective,
            "bank_rad": None if args.bank is None else args.bank * DEG,
            "turn_rate_rad_s": None if args.turn_rate is None else args.turn_rate * DEG,
            "load_factor": args.load_factor}


def _trim(args):
    from ..analysis.trim import make_spec, solve_trim
    alt = parse_length_ft(args.alt, "--alt")
    model = _model(args)
    _check_condition(model.vehicle, args, args.mach, alt)
    spec = make_spec(model, args.mode, args.mach, alt, **_spec_options(args))
    return solve_trim(model, spec)


def _no_trim(args, exc):
    from .report import trim_report
    if args.json:
        print(json.dumps(exc.result.to_dict(), indent=2, default=str))
    else:
        print(trim_report(exc.result))
    _say(f"ghv: no trim: {'; '.join(exc.result.reasons)}")
    return 3


def _output_path(value, suffixes, flag="-o/--output"):
    """Check an output path before any work: a known suffix, an existing folder, not a folder itself."""
    if value is None:
        return None
    path = Path(value)
    if path.suffix.lower() not in suffixes:
        raise GHVInputError(f"{flag}: {value!r} must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise GHVInputError(f"{flag}: {value!r} is a folder")
    parent = path.parent
    for above in [parent, *parent.parents]:
        if above.exists() and not above.is_dir():
            raise GHVInputError(f"{flag}: {str(above)!r} is a file, not a folder")
    if not parent.is_dir():
        raise GHVInputError(f"{flag}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise GHVInputError(f"{flag}: folder {str(parent)!r} is not writable")
    if path.exists() and not path.is_file():
        raise GHVInputError(f"{flag}: {value!r} exists and is not a regular file")
    return path


def cmd_trim(args):
    from ..analysis.trim import TrimError
    from .export import write_trim
    from .report import trim_report
    out = _output_path(args.output, (".json",))
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    if out is not None:
        _written(write_trim(res, out))
    print(json.dumps(res.to_dict(), indent=2, default=str) if args.json else trim_report(res))
    return 0


def _names(text):
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()]


def cmd_linearize(args):
    from ..analysis.linearize import linearize
    from ..analysis.modes import modes
    from ..analysis.trim import TrimError
    from .export import linear_model_dict, write_linear_model
    from .report import linear_model_report, trim_report
    out = _output_path(args.output, (".mat", ".json"))
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    lin = linearize(res, _names(args.states), _names(args.inputs), _names(args.outputs))
    if out is not None:
        _written(write_linear_model(lin, out))
    if args.json:
        print(json.dumps({"trim": res.to_dict(), "linear_model": linear_model_dict(lin)}, indent=2, default=str))
        return 0
    print(trim_report(res))
    print()
    print(linear_model_report(lin, modes(lin)))
    if out is not None:
        print(f"\nwrote {out}")
    return 0


#: the largest interval error (scaled) of a solution not reported as coarse, without a mesh tolerance
COARSE_MESH_ERROR = 1e-3
#: the largest sweep run unless told otherwise (--allow-large): points of the grid
MAX_SWEEP_POINTS = 100_000
#: the largest Monte Carlo run unless told otherwise (--allow-large): samples
MAX_SAMPLES = 100_000


def _range(text, name, limit=MAX_SWEEP_POINTS):
    """``a,b,c`` or ``start:stop:step`` (the end point exact: the last point is ``stop`` when the steps
    reach it within rounding), at most ``limit`` values."""
    bad = GHVInputError(f"--{name}: {text!r} is not a list a,b,c or a range start:stop:step of finite numbers")
    try:
        parts = [float(v) for v in text.split(":" if ":" in text else ",") if v.strip() or ":" in text]
    except ValueError:
        raise bad from None
    if not parts or not all(math.isfinite(v) for v in parts):
        raise bad
    if ":" not in text:
        return parts
    if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
        raise bad
    a, b, step = parts
    span = (b - a) / step
    if span + 1 > limit:
        raise GHVInputError(f"--{name}: {text!r} has {span + 1:,.0f} values, more than the limit of {limit:,} "
                            "(a coarser step, or --allow-large)")
    n = int(math.floor(span + 1e-9)) + 1
    values = [a + i * step for i in range(n)]
    if abs(values[-1] - b) <= 1e-9 * max(1.0, abs(b)):
        values[-1] = b
    return values


def cmd_sweep(args):
    from ..analysis.sweep import sweep
    from . import plots
    from .export import sweep_csv, sweep_dict, write_sweep
    out = _output_path(args.output, (".csv", ".json", ".parquet"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    limit = math.inf if args.allow_large else MAX_SWEEP_POINTS
    machs = _range(args.mach, "mach", limit)
    if (args.alt is None) == (args.qbar is None):
        raise GHVInputError("sweep: give --alt (a Mach x altitude grid) or --qbar (constant dynamic-pressure lines)")
    alts = None if args.alt is None else [parse_length_ft(a, "--alt") for a in args.alt.split(",")] \
        if ":" not in args.alt else _range(args.alt, "alt", limit)
    qbars = None if args.qbar is None else _range(args.qbar, "qbar", limit)
    parquet = out is not None and out.suffix.lower() == ".parquet"
    if args.resume and not parquet:
        raise GHVInputError("--resume: needs -o FILE.parquet (the parts of the run sit beside it)")
    scaled = args.workers is not None or args.scheduler is not None or parquet or args.linear_models or args.modes_plot
    if scaled:
        from ..scale.runner import check_workers, scheduler_from
        check_workers(args.workers, args.allow_large, "--workers")
        scheduler_from(args.scheduler)
    points = len(machs) * len(alts or qbars)
    if points > limit:
        raise GHVInputError(f"sweep: {points:,} points, more than the limit of {MAX_SWEEP_POINTS:,} "
                            "(coarser steps, or --allow-large)")
    model = _model(args)
    for m in machs:
        _check_condition(model.vehicle, args, m, alts[0] if alts else 0.0)
    for a in alts or []:
        _check_condition(model.vehicle, args, machs[0], a)
    for q in qbars or []:
        _in_range("qbar", q, 10.0, 10000.0, " psf")
    total = len(machs) * len(alts or qbars)

    from ..core.progress import ProgressLine
    line = ProgressLine(sys.stderr)

    def progress(done, n):
        line.show(f"trim {done}/{n}", final=done == n)

    if scaled:
        return _sweep_scaled(args, model, machs, alts, qbars, out, plot, total)
    res = sweep(model, machs, altitudes_ft=alts, qbars_psf=qbars, mode=args.mode, progress=progress,
                **_spec_options(args))
    if out is not None:
        _written(write_sweep(res, out))
    if plot is not None:
        _written(plots.save(plots.sweep_feasibility(res) if alts else plots.sweep_trim_lines(res), plot))
    if args.json:
        print(json.dumps(sweep_dict(res), indent=2, default=str))
    else:
        print(f"{res.trimmed} of {total} points trimmed in {res.wall_s:.2f} s ({total / res.wall_s:.0f} trims/s)")
        print(sweep_csv(res), end="")
    return 0


def _sweep_scaled(args, model, machs, alts, qbars, out, plot, total):
    """The sweep in chunks on Dask (or serially with --workers 1), Parquet or CSV/JSON out."""
    from ..analysis.sweep import SweepResult
    from ..scale.sweep import distributed_sweep
    from . import plots
    from .export import sweep_csv, sweep_dict, write_sweep
    if args.chunk < 1:
        raise GHVInputError(f"--chunk: must be >= 1, got {args.chunk}")
    parquet = out is not None and out.suffix.lower() == ".parquet"
    family = _output_path(args.linear_models, (".mat",), "--linear-models")
    spread = _output_path(args.modes_plot, plots.FIGURE_SUFFIXES, "--modes-plot")
    cols, rows, stats = distributed_sweep(args.vehicle, _vehicle_options(args), machs, alts, qbars, args.mode,
                                          _spec_options(args), args.workers, args.scheduler, args.chunk,
                                          out if parquet else None,
                                          args.resume, progress=not args.json,
                                          linearize=family is not None or spread is not None)
    lins = stats.pop("linear_models", None)
    if spread is not None:
        if not any(lin is not None for lin in lins):
            raise GHVInputError("--modes-plot: no point of the grid trimmed")
        _written(plots.save(plots.mode_spread([lin for lin in lins if lin is not None]), spread))
    if family is not None:
        from .export import save_grid_mat
        keep = [k for k, lin in enumerate(lins) if lin is not None]
        if not keep:
            raise GHVInputError("--linear-models: no point of the grid trimmed")
        grid = {"mach": [rows[k]["mach"] for k in keep], "altitude_ft": [rows[k]["altitude_ft"] for k in keep],
                "dynamic_pressure_psf": [rows[k]["dynamic_pressure_psf"] for k in keep]}
        lines = ("altitude_ft", alts) if alts else ("dynamic_pressure_psf", qbars)
        axes = {"mach": machs, lines[0]: lines[1]}
        cells = [(k % len(machs), k // len(machs)) for k in keep]      # rows: line by line, Mach ascending
        _written(save_grid_mat([lins[k] for k in keep], grid, family, axes, cells))
        stats["linear_models_written"] = len(keep)
    res = SweepResult(rows, [], "grid" if alts else "corridor", stats["wall_s"], cols)
    if out is not None:
        if parquet:
            _written(out)
        else:
            _written(write_sweep(res, out))
    if plot is not None:
        _written(plots.save(plots.sweep_feasibility(res) if alts else plots.sweep_trim_lines(res), plot))
    if args.json:
        print(json.dumps({**sweep_dict(res), "run": stats}, indent=2, default=str))
        return 0
    print(f"{res.trimmed} of {total} points trimmed in {stats['wall_s']:.2f} s ({stats['chunks']} chunks, "
          f"{stats['run_chunks']} run here, {stats['trims_per_s']:.0f} trims/s)")
    if out is None:
        print(sweep_csv(res), end="")
    return 0


# ----------------------------------------------------------------------------- optimize

def cmd_optimize(args):
    from ..core.interrupt import Interrupted
    from ..optimal_control.driver import run
    from ..optimal_control.nlp import OCPError, check_size
    from . import plots, problem_file
    from .report import audit_dict, audit_report, ocp_failure_report, solution_report
    path = problem_file.resolve(args.file)      # a built-in problem by name also works
    out = _output_path(args.output, (".csv", ".json", ".mat"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    if args.intervals is not None and args.intervals < 1:
        raise GHVInputError(f"--intervals: must be >= 1, got {args.intervals}")
    if args.mesh_tolerance is not None and not (math.isfinite(args.mesh_tolerance) and args.mesh_tolerance > 0):
        raise GHVInputError(f"--mesh-tolerance: must be a positive number, got {args.mesh_tolerance}")
    problem = problem_file.load(path, {"transcription": args.transcription, "intervals": args.intervals},
                                propulsion_model=args.propulsion, aero_calibration=args.aero_calibration)
    check_size(problem, args.allow_large, "--allow-large")     # before any work and any output
    progress = not args.quiet
    if progress:
        print(f"optimizing {problem.name} ({path})", file=sys.stderr)
    try:
        result = run(problem, mesh_tolerance=args.mesh_tolerance, progress=progress, allow_large=args.allow_large)
        sol = result.solution
        if progress:
            for k, rd in enumerate(result.rounds):
                print(f"  mesh round {k}: intervals {rd.intervals}, max error {rd.max_error:.2e}", file=sys.stderr)
    except OCPError as exc:
        if args.json:
            print(json.dumps({**exc.report, "solver_status": exc.report["status"], "status": "not converged",
                              "reason": f"IPOPT {exc.report['status']}"}, indent=2, default=str))
        else:
            print(ocp_failure_report(exc.report))
        if args.keep_last_iterate:
            _write_solution(exc.solution, out, plot)
            _say("ghv: kept the last iterate, marked as not converged")
        _say(f"ghv: no solution: IPOPT {exc.report['status']}")
        return 3
    except Interrupted as exc:
        if args.keep_last_iterate and exc.partial is not None:
            _write_solution(exc.partial, out, plot)
            _WRITTEN.clear()          # kept on purpose
            _say("ghv: kept the last iterate, marked as not converged")
        raise
    _write_solution(sol, out, plot)
    audit = sol.audit()
    summary = {**sol.summary(), "run": {"solves": result.solves, "total_iterations": result.total_iterations,
                                        "total_solve_s": result.total_solve_s, "wall_s": result.wall_s,
                                        "max_interval_error": result.max_error},
               "audit": audit_dict(audit)}
    limit = args.mesh_tolerance or problem.mesh_tolerance or COARSE_MESH_ERROR
    if result.max_error > limit:
        _say(f"ghv: warning: the mesh is coarse: the largest interval error is {result.max_error:.2g} (scaled), above "
              f"{limit:g}; refine it with --mesh-tolerance or more --intervals")
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
        return _audit_exit(audit, args)
    print(solution_report(sol, summary))
    print(f"  in all: {result.total_iterations} IPOPT iterations in {len(result.solves)} solve(s), "
          f"{result.total_solve_s:.3f} s solving and building, {result.wall_s:.2f} s for the run")
    print("\n".join(audit_report(audit)))
    _print_files(out, plot)
    return _audit_exit(audit, args)


def _audit_exit(audit, args):
    """0, or 4 (with one line on stderr) when ``--strict`` and the audit failed."""
    if audit.passed:
        return 0
    names = "; ".join(c.name for c in audit.failed)
    if args.strict:
        _say(f"ghv: the admissibility audit failed ({names}); exit 4 (--strict)")
        return 4
    _say(f"ghv: warning: the admissibility audit failed: {names} (--strict makes this exit 4)")
    return 0


def _write_solution(sol, out, plot):
    from . import plots
    from .export import write_solution
    if out is not None:
        _written(write_solution(sol, out))
    if plot is not None:
        _written(plots.save(plots.solution(sol), plot))


def cmd_simulate(args):
    from ..analysis.audit import simulation_audit as sim_audit
    from . import plots, scenario_file
    from .export import simulation_summary, write_simulation
    from .report import audit_dict, audit_report
    out = _output_path(args.output, (".csv", ".json", ".mat"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    scenario = scenario_file.load(args.file)
    progress = None
    if not args.quiet:
        print(f"simulating {scenario.name} ({scenario.path}): {scenario.duration_s:g} s, {scenario.method}",
              file=sys.stderr)

        from ..core.progress import ProgressLine
        line = ProgressLine(sys.stderr)

        def progress(t, tf):
            line.show(f"  t = {t:8.2f} / {tf:g} s", final=t >= tf - 1e-9)
    sim = scenario.run(progress=progress)
    if progress is not None:
        line.close()                   # a run stopped early by an event leaves its line open
    if out is not None:
        _written(write_simulation(sim, out, scenario))
    if plot is not None:
        _written(plots.save(plots.simulation(sim, scenario.name), plot))
    audit = sim_audit(sim, scenario.name)
    summary = {**simulation_summary(sim, scenario), "audit": audit_dict(audit)}
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
        return _audit_exit(audit, args)
    print(f"{scenario.name}: {sim.status} at t = {sim.final_time_s:.2f} s"
          + (f" ({sim.stop_reason})" if sim.stop_reason else ""))
    for k, v in summary["final_state"].items():
        print(f"  {k:24s} {v:14.6g}")
    run = summary["run"]
    print(f"  {run['method']}: {run['steps']} steps in {run['wall_s']:.3f} s "
          f"(+ {run['build_s']:.2f} s building, {run['compile_s']:.2f} s compiling)")
    print("\n".join(audit_report(audit)))
    _print_files(out, plot)
    return _audit_exit(audit, args)


def _altitudes(text):
    vals = [parse_length_ft(v.strip(), "--alt") for v in text.split(",") if v.strip()]
    if not vals:
        raise GHVInputError(f"--alt: {text!r} names no altitude")
    return vals


def cmd_earth_effects(args):
    from ..analysis.earth_effects import COLUMNS, earth_effects
    from . import plots
    out = _output_path(args.output, (".csv", ".json"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    machs = _range(args.mach, "mach")
    if any(m < 0 or m > 40 for m in machs):
        raise GHVInputError(f"--mach: {args.mach!r}: Mach numbers must lie in 0..40")
    alts = _altitudes(args.alt)
    from ..physics.atmosphere import ALT_MAX_FT
    for h in alts:
        _in_range("alt", h, 0.0, ALT_MAX_FT, " ft")
    lat, hdg = args.latitude * DEG, args.heading * DEG
    _in_range("latitude", args.latitude, -90.0, 90.0, " deg")
    rows = earth_effects(machs, alts, lat, hdg)
    doc = {"latitude_deg": args.latitude, "heading_deg": args.heading, "rows": rows}
    if out is not None:
        if out.suffix.lower() == ".json":
            from .export import write_json
            _written(write_json(doc, out))
        else:
            from .export import write_text
            lines = [",".join(COLUMNS)] + [",".join(repr(r[c]) for c in COLUMNS) for r in rows]
            _written(write_text("\n".join(lines) + "\n", out))
    if plot is not None:
        _written(plots.save(plots.earth_effects(rows), plot))
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"Earth effects as % of gravity (latitude {args.latitude:g} deg, heading {args.heading:g} deg)")
    print(f"  {'Mach':>6s} {'altitude_ft':>12s} {'V^2/r':>10s} {'Coriolis':>10s} {'rotation':>10s}")
    for r in rows:
        print(f"  {r['mach']:6.2f} {r['altitude_ft']:12,.0f} {r['centrifugal_radius_pct']:10.4f} "
              f"{r['coriolis_pct']:10.4f} {r['centrifugal_rotation_pct']:10.4f}")
    _print_files(out, plot)
    return 0


def cmd_fit(args):
    from . import plots
    from .export import write_json
    out = _output_path(args.output, (".json",))
    if out is None:
        raise GHVInputError("-o/--output: give the coefficient file to write (.json)")
    if not (1 <= args.max_order <= 7):
        raise GHVInputError(f"--max-order: must be in 1..7, got {args.max_order}")
    plot_dir = None
    if args.plot is not None:
        plot_dir = Path(args.plot)
        if not plot_dir.is_dir():
            raise GHVInputError(f"--plot: {args.plot!r} is not an existing folder")
    if args.template is not None and not Path(args.template).is_file():
        raise GHVInputError(f"--template: no file {args.template!r}")
    inputs = [Path(t) for t in args.tables] + ([Path(args.template)] if args.template else [])
    for given in inputs:
        if given.exists() and out.exists() and given.resolve() == out.resolve():
            raise GHVInputError(f"-o/--output: {str(out)!r} is an input of the fit; write the coefficients elsewhere")
    vehicle = _model(args).vehicle
    if not hasattr(vehicle, "fit_aero"):
        raise GHVInputError(f"--vehicle: {args.vehicle!r} has no aerodynamic-table fitting (Vehicle.fit_aero)")
    fit = vehicle.fit_aero(args.tables, select=args.select, max_order=args.max_order,
                           priority=_names(args.priority) if args.priority else None, template=args.template,
                           keep_residuals=args.keep_residuals, name=Path(out).stem,
                           progress=None if args.quiet else lambda line: print(line, file=sys.stderr, flush=True))
    _written(write_json(fit.doc, out))
    reports = [r.as_dict() for r in fit.reports]
    if plot_dir is not None:
        for coeff in sorted({r["coefficient"] for r in reports}):
            _written(plots.save(plots.fit_residuals(fit.residuals(coeff), coeff), plot_dir / f"fit_{coeff}.png"))
        _written(plots.save(plots.coverage(fit.coverage()), plot_dir / "coverage.png"))
    summary = {"status": "fitted", "file": str(out), "select": args.select, "max_order": args.max_order,
               "tables": len(reports), "points": len(fit.tables), "sources": fit.tables.sources(),
               "missing_for_a_model": fit.missing, "fits": reports}
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
        return 0
    print(f"{len(reports)} tables fitted ({args.select}, max order {args.max_order}) from {len(fit.tables):,} points")
    print(f"  {'regime':11s} {'coef':4s} {'part':13s} {'terms':>5s} {'order':>5s} {'rms':>10s} {'max err':>10s} "
          f"{'cond':>9s}")
    for r in reports:
        print(f"  {r['regime']:11s} {r['coefficient']:4s} {r['part']:13s} {len(r['terms']):5d} {r['order']:5d} "
              f"{r['rms']:10.3g} {r['max_error']:10.3g} {r['condition']:9.2g}")
    if fit.missing:
        print(f"  not a complete model (no {', '.join(fit.missing)}): the vehicle cannot load it")
    print(f"  written: {out}")
    return 0


def cmd_montecarlo(args):
    import numpy as np

    from ..scale.montecarlo import run_montecarlo
    from . import montecarlo_file, plots
    from .export import rows_csv, write_json, write_text
    out = _output_path(args.output, (".csv", ".json", ".parquet"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    if args.resume and (out is None or out.suffix.lower() != ".parquet"):
        raise GHVInputError("--resume: needs -o FILE.parquet (the file whose parts an interrupted run left)")
    from ..scale.runner import check_workers, scheduler_from
    check_workers(args.workers, args.allow_large, "--workers")
    scheduler_from(args.scheduler)
    if args.samples is not None and args.samples < 1:
        raise GHVInputError(f"--samples: must be >= 1, got {args.samples}")
    if args.samples is not None and args.samples > MAX_SAMPLES and not args.allow_large:
        raise GHVInputError(f"--samples: {args.samples:,} samples, more than the limit of {MAX_SAMPLES:,} "
                            "(--allow-large to lift it)")
    mc = montecarlo_file.load(args.file)
    if args.samples is not None:
        mc.samples = args.samples
    if mc.samples > MAX_SAMPLES and not args.allow_large:
        raise GHVInputError(f"montecarlo.samples: {mc.samples:,} samples in {args.file}, more than the limit of "
                            f"{MAX_SAMPLES:,} (--allow-large to lift it)")
    parquet = out if out is not None and out.suffix.lower() == ".parquet" else None
    rows, stats = run_montecarlo(mc, args.workers, args.scheduler, progress=not args.quiet, out=parquet,
                                 resume=args.resume)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    if parquet is not None:
        _written(parquet)
    elif out is not None and out.suffix.lower() == ".json":
        _written(write_json({**mc.metadata(), "run": stats, "columns": columns, "rows": rows}, out))
    elif out is not None:
        _written(write_text(rows_csv(rows, columns), out))
    if plot is not None:
        _written(plots.save(plots.montecarlo(rows, mc.name), plot))
    summary = {}
    for c in columns:
        v = np.array([r[c] for r in rows if isinstance(r.get(c), (int, float)) and r.get(c) is not None], float)
        if c != "sample" and v.size:
            summary[c] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                          "min": float(v.min()), "p05": float(np.percentile(v, 5)),
                          "p95": float(np.percentile(v, 95)), "max": float(v.max()), "n": int(v.size)}
    doc = {"status": "done", "montecarlo": mc.name, "kind": mc.kind, "seed": mc.seed, "run": stats,
           "summary": summary}
    if args.json:
        print(json.dumps(doc, indent=2, default=str))
        return 0
    verb = "trimmed" if mc.kind == "trim" else "converged"
    invalid = f", {stats['invalid']} invalid (drawn outside the model)" if stats["invalid"] else ""
    print(f"{mc.name}: {stats['succeeded']} of {stats['samples']} samples {verb}{invalid} in {stats['wall_s']:.2f} s "
          f"({stats['samples_per_s']:.2f} samples/s)")
    if mc.kind == "trajectory":
        nominal = ", ".join(f"{k} {v:.6g}" for k, v in stats["nominal"].items() if k.startswith(("objective",
                                                                                                   "fuel")))
        print(f"  nominal ({stats['nominal_s']:.1f} s, intervals {stats['nominal_intervals']}): {nominal}")
    for c, d in summary.items():
        print(f"  {c:28s} mean {d['mean']:12.5g}  std {d['std']:10.3g}  5-95 % [{d['p05']:.5g}, {d['p95']:.5g}]")
    _print_files(out, plot)
    return 0


# ----------------------------------------------------------------------------- the parser

def make_parser(model=None):
    """The argument parser; ``model`` adds its controls as flags of ``aero`` and ``model``."""
    p = _Parser(prog="ghv", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"ghv_casadi {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    a = sub.add_parser("aero", help="the aerodynamic coefficients of the vehicle's database at a condition")
    a.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (within the vehicle's data)")
    a.add_argument("--alpha", type=_finite("alpha"), required=True, help="angle of attack [deg] (within the data)")
    a.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    a.add_argument("--tables", action="store_true",
                   help="use the database's tabulated form (the vehicle's aero='tables' option, where it has one)")
    _vehicle_args(a, earth=False)
    a.add_argument("--json", action="store_true", help="machine-readable output")
    if model is not None:
        _control_args(a, model.controls.with_role("surface"))
    a.set_defaults(func=cmd_aero)

    m = sub.add_parser("model", help="the model's outputs (forces, moments, thrust, fuel flow, mass properties...) "
                                     "at a flight condition")
    m.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number")
    m.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 20km (feet by default)")
    m.add_argument("--alpha", type=_finite("alpha"), default=2.0, help="angle of attack [deg] (default 2)")
    m.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    m.add_argument("--weight", type=_finite("weight"), default=None,
                   help="weight [lbf] (default: the vehicle's)")
    _vehicle_args(m)
    m.add_argument("--json", action="store_true", help="machine-readable output")
    if model is not None:
        _control_args(m, model.controls)
    m.set_defaults(func=cmd_model)

    t = sub.add_parser("trim", help="trim the vehicle at a flight condition (one NLP, IPOPT)")
    _condition_args(t)
    t.add_argument("-o", "--output", help="also write the trim as JSON to this file")
    t.set_defaults(func=cmd_trim)

    lz = sub.add_parser("linearize", help="trim, then the exact linear model (A, B, C, D) and its modes")
    _condition_args(lz)
    lz.add_argument("-o", "--output", help="write the linear model: .mat (MATLAB/Octave) or .json")
    lz.add_argument("--states", help="comma-separated state names (default: the vehicle's set)")
    lz.add_argument("--inputs", help="comma-separated input names")
    lz.add_argument("--outputs", help="comma-separated output names")
    lz.set_defaults(func=cmd_linearize)

    sw = sub.add_parser("sweep", help="trim over a Mach x altitude grid or along constant dynamic-pressure lines")
    sw.add_argument("--mach", required=True, help="Mach numbers: a,b,c or start:stop:step")
    sw.add_argument("--alt", help="altitudes [ft] (a,b,c or start:stop:step; units allowed in a list)")
    sw.add_argument("--qbar", help="dynamic pressures [lbf/ft^2] (a,b,c or start:stop:step), e.g. 500,2260")
    _condition_args(sw, sweep=True)
    sw.add_argument("-o", "--output", help="write the table: .csv or .json")
    sw.add_argument("--plot", help="write a figure (.png): feasibility map (grid) or trim vs Mach (corridor)")
    sw.add_argument("--allow-large", action="store_true",
                    help="sweep more than 100,000 points, or on more worker processes than 4 a core")
    sw.add_argument("--workers", type=int, default=None,
                    help="trim in parallel on a Dask LocalCluster of N worker processes (1: serially, in chunks; "
                         "needs the 'scale' extra otherwise)")
    sw.add_argument("--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:8786 (or set "
                                                      "DASK_SCHEDULER_ADDRESS)")
    sw.add_argument("--chunk", type=int, default=25, help="neighbouring points a task (default 25)")
    sw.add_argument("--resume", action="store_true", help="finish an interrupted Parquet sweep (-o FILE.parquet)")
    sw.add_argument("--modes-plot", metavar="FILE.png", help="the eigenvalue spread vs Mach of the exact linear "
                                                          "models over the grid (linearized on the workers)")
    sw.add_argument("--linear-models", metavar="FILE.mat",
                    help="also linearize every trimmed point and write the family: A, B, C, D stacked over the "
                         "grid (nx x nx x N ...) with the grid axes (Grid.mach, Grid.altitude_ft), for MATLAB/Octave")
    sw.set_defaults(func=cmd_sweep)

    o = sub.add_parser("optimize", help="solve a trajectory optimisation problem file (ocp/*.toml)")
    o.add_argument("file", help="problem file (TOML); a name in the installed ocp/ folder also works")
    o.add_argument("-o", "--output", help="write the solution: .csv (dense samples), .json or .mat")
    o.add_argument("--plot", help="write a figure of states, controls, dynamic pressure, altitude vs Mach")
    o.add_argument("--transcription", choices=("trapezoidal", "hermite_simpson", "radau"), help="override the file's")
    o.add_argument("--intervals", type=int, help="override the file's number of intervals")
    o.add_argument("--mesh-tolerance", type=float, help="refine the mesh to this scaled error")
    o.add_argument("--keep-last-iterate", action="store_true",
                   help="on failure or Ctrl-C, still write the last iterate (marked as not converged)")
    o.add_argument("--allow-large", action="store_true",
                   help="build NLPs above the limit of 200,000 variables (memory and time grow with them)")
    _propulsion_arg(o)
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")
    o.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    o.add_argument("--aero-calibration", choices=("none", "wind_tunnel"),
                   help="the vehicle's aerodynamic calibration option (its 'calibration'): 'none' or 'wind_tunnel' "
                        "(docs/admissibility.md); replaces the file's [problem] aero_calibration")
    o.add_argument("--strict", action="store_true",
                   help="exit 4 when the admissibility audit of the optimum fails (docs/cli.md#the-audit)")
    o.set_defaults(func=cmd_optimize)

    si = sub.add_parser("simulate", help="fly a simulation scenario file (scenarios/*.toml): 6-DOF, open or "
                                         "closed loop")
    si.add_argument("file", help="scenario file (TOML); a name in the installed scenarios/ folder also works")
    si.add_argument("-o", "--output", help="write the time histories: .csv, .json or .mat")
    si.add_argument("--plot", help="write a figure of the time histories (.png, .pdf, .svg)")
    si.add_argument("--quiet", action="store_true", help="no progress on stderr")
    si.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    si.add_argument("--strict", action="store_true",
                    help="exit 4 when the admissibility audit of the flight fails (docs/cli.md#the-audit)")
    si.set_defaults(func=cmd_simulate)

    ee = sub.add_parser("earth-effects", help="centrifugal, Coriolis and rotation accelerations as %% of gravity "
                                              "vs Mach (after Fig. 2 of the APISAT 2014 paper)")
    ee.add_argument("--mach", default="0:25:1", help="Mach numbers: a,b,c or start:stop:step (default 0:25:1)")
    ee.add_argument("--alt", default="30km,40km,50km,60km", help="altitudes, e.g. 30km,40km or 100000 (ft)")
    ee.add_argument("--latitude", type=_finite("latitude"), default=0.0, help="latitude [deg] (default 0)")
    ee.add_argument("--heading", type=_finite("heading"), default=90.0,
                    help="heading [deg from north] (default 90, east)")
    ee.add_argument("-o", "--output", help="write the table: .csv or .json")
    ee.add_argument("--plot", help="write the figure (.png, .pdf, .svg)")
    ee.add_argument("--json", action="store_true", help="machine-readable output")
    ee.set_defaults(func=cmd_earth_effects)

    fi = sub.add_parser("fit", help="fit aerodynamic tables (CSV long format or breakpoint JSON) by least squares "
                                    "into a coefficient file the model flies (--aero FILE)")
    fi.add_argument("tables", nargs="+", help="tables: .csv (long format) or .json (breakpoint tables); several "
                                              "are merged by --priority")
    fi.add_argument("-o", "--output", help="the coefficient file to write (.json)")
    fi.add_argument("--select", choices=("cv", "aic", "published"), default="cv",
                    help="terms: cross-validated order (default), Akaike's criterion, or the template's structure")
    fi.add_argument("--max-order", type=int, default=7, help="highest total order of the candidates (1..7, default 7)")
    fi.add_argument("--priority", help="source names, best first (e.g. wind_tunnel,cfd,apas); default: as given")
    fi.add_argument("--template", help="coefficient file of the published structure, units and mirrors "
                                       "(default the vehicle's own published set)")
    fi.add_argument("--keep-residuals", action="store_true",
                    help="let a surface increment be nonzero undeflected (default: only terms with the deflection)")
    fi.add_argument("--plot", help="folder for the figures: residuals per coefficient, coverage by source")
    fi.add_argument("--quiet", action="store_true", help="no progress on stderr")
    fi.add_argument("--json", action="store_true", help="machine-readable report on stdout")
    _vehicle_args(fi, earth=False)
    fi.set_defaults(func=cmd_fit)

    mc = sub.add_parser("montecarlo", help="Monte Carlo dispersions of a trim and its modes, or of an optimal "
                                           "trajectory (a TOML file), on Dask or serially")
    mc.add_argument("file", help="Monte Carlo file (TOML); a name in the installed scenarios/ folder also works")
    mc.add_argument("--samples", type=int, default=None, help="override the file's number of samples")
    mc.add_argument("--workers", type=int, default=None, help="Dask LocalCluster worker processes (1: serially; "
                                                              "default one per core)")
    mc.add_argument("--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:8786")
    mc.add_argument("-o", "--output", help="the samples: .parquet (parts written as they finish), .csv or .json")
    mc.add_argument("--resume", action="store_true", help="finish an interrupted run of -o FILE.parquet: only the "
                                                          "samples with no part are run")
    mc.add_argument("--allow-large", action="store_true",
                    help="more than 100,000 samples, or more worker processes than 4 a core")
    mc.add_argument("--plot", help="histograms and scatter of the dispersions (.png, .pdf, .svg)")
    mc.add_argument("--quiet", action="store_true", help="no progress on stderr")
    mc.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    mc.set_defaults(func=cmd_montecarlo)

    from ..vehicles import BUILTIN
    s = sub.add_parser("signals", help="list a model's states, controls, parameters and outputs with units",
                       description=f"built-in vehicles: {', '.join(BUILTIN)}")
    _vehicle_args(s, earth=False)
    s.add_argument("--eom", choices=("flat", "spherical", "point_mass"), default=None,
                   help="equations of motion (the vehicle's 'eom' option, where it has one; default flat)")
    s.set_defaults(func=cmd_signals)
    return p


def _parse(argv):
    """Parse ``argv``; for ``aero`` and ``model`` the vehicle is built first, so that its controls
    become flags (and appear in ``--help``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in VEHICLE_OPTION_COMMANDS:
        pre = _Parser(add_help=False)
        _vehicle_args(pre, earth=argv[0] == "model")
        pre.add_argument("--tables", action="store_true")
        known, _ = pre.parse_known_args(argv[1:])
        model = _model(known)
        args = make_parser(model).parse_args(argv)
        return args, (model,)
    return make_parser().parse_args(argv), ()


#: the files this run wrote (removed again when a later step fails: no partial output)
_WRITTEN = []


def _written(path):
    _WRITTEN.append(Path(path))
    return path


def _undo_writes():
    for path in _WRITTEN:
        try:
            path.unlink()
        except OSError:
            pass
    _WRITTEN.clear()


def _print_files(out, plot):
    """The footer of a command's report: the files it wrote."""
    for label, f in (("written", out), ("plot", plot)):
        if f:
            print(f"  {label}: {f}")


def _say(message):
    """A message on stderr, on a line of its own (a progress line left open is ended first)."""
    from ..core.progress import end_line
    end_line()
    print(message, file=sys.stderr)


def _fail(json_mode, code, status, message, prefix="error: "):
    """The one-line error on stderr (and, with --json, one JSON object on stdout); the exit code."""
    _undo_writes()
    if json_mode:
        print(json.dumps({"status": status, "reason": message}, indent=2, default=str))
    _say(f"ghv: {prefix}{message}")
    return code


def main(argv=None):
    """Run the command line; returns the exit code (0, 2 bad input, 3 no solution, 130 interrupted).

    SIGTERM exits with 143; neither signal leaves a file behind."""
    from ..core.interrupt import Interrupted, check, pending, watch
    argv = list(sys.argv[1:] if argv is None else argv)
    json_mode = "--json" in argv
    _WRITTEN.clear()
    try:
        with watch():
            try:
                args, extra = _parse(argv)
                code = args.func(args, *extra) or 0
            except Exception:
                if pending():          # a signal swallowed by a library and turned into its own error
                    check()
                raise
            check()                    # a signal a library swallowed without a trace: still an interrupt
        _WRITTEN.clear()
        return code
    except Interrupted as exc:
        return _fail(json_mode, 130, "interrupted", "interrupted" + (f" {exc.detail}" if exc.detail else ""), "")
    except KeyboardInterrupt:
        return _fail(json_mode, 130, "interrupted", "interrupted", "")
    except SystemExit as exc:
        _undo_writes()
        raise exc
    except GHVInputError as exc:
        from ..analysis.trim import TrimError
        if isinstance(exc, TrimError):     # a trim failing where a command did not expect it
            return _fail(json_mode, 3, "failed", "; ".join(exc.result.reasons), "no trim: ")
        return _fail(json_mode, 2, "error", str(exc))
    except BrokenPipeError:
        return 0
    except OSError as exc:                 # a file that could not be written after all
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        return _fail(json_mode, 2, "error", f"cannot write{where}: {exc.strerror or exc}")


if __name__ == "__main__":
    sys.exit(main())
