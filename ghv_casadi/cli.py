"""The ``ghv`` command line.  No physics here: it parses, calls the library, and prints.

Exit codes: 0 success; 2 bad input (one line naming the parameter and its valid range);
3 no trim exists at the condition (the report is printed, no file is written).
"""
import argparse
import json
import math
import sys

from . import __version__
from .errors import GHVInputError
from .units import DEG, RAD2DEG, parse_length_ft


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


def _aero_options(args):
    from .aero.keshmiri import AeroOptions
    return AeroOptions(control_residuals=args.residuals)


def cmd_aero(args):
    from .aero.keshmiri import KeshmiriAero
    from .aero.tables import TabulatedAero
    KeshmiriAero.check_validity(args.mach, args.alpha, args.right_elevon, args.left_elevon, args.rudder)
    _in_range("beta", args.beta, -10.0, 10.0, " deg")
    cls = TabulatedAero if args.tables else KeshmiriAero
    aero = cls(_aero_options(args))
    coef = aero(args.mach, args.alpha * DEG, args.beta * DEG, args.right_elevon * DEG, args.left_elevon * DEG,
                args.rudder * DEG)
    inputs = {"mach": args.mach, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "right_elevon_deg": args.right_elevon, "left_elevon_deg": args.left_elevon, "rudder_deg": args.rudder}
    if args.json:
        print(json.dumps({**coef, "reference": "moment reference centre (124.01 ft from the nose)",
                          "inputs": inputs, "options": aero.describe()}, indent=2))
        return
    print(f"GHV aerodynamic coefficients about the moment reference centre ({aero.name})")
    print("  " + ", ".join(f"{k} = {v:g}" for k, v in inputs.items()))
    for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
        print(f"  {k:<3} {coef[k]: .6f}")
    opts = aero.describe()
    print(f"  options: control_residuals={opts['control_residuals']}, blend {opts['blend_sub_super']} / "
          f"{opts['blend_super_hyper']} (Mach), out_of_range={opts['out_of_range']}")


MODEL_ROWS = [
    ("Flight condition", [("mach", "Mach", "-"), ("airspeed", "velocity", "ft/s"),
                          ("dynamic_pressure", "dynamic pressure", "lbf/ft^2"), ("density", "density", "slug/ft^3")]),
    ("Aerodynamics (coefficients about the MRC)", [("CL", "CL", "-"), ("CD", "CD", "-"), ("CY", "CY", "-"),
                                                   ("Cl", "Cl", "-"), ("Cm", "Cm", "-"), ("Cn", "Cn", "-"),
                                                   ("lift_over_drag", "L/D", "-")]),
    ("Forces", [("lift", "lift", "lbf"), ("drag", "drag", "lbf"), ("side_force", "side force", "lbf"),
                ("thrust_out", "thrust", "lbf"), ("load_factor", "load factor", "-")]),
    ("Moments about the c.g.", [("roll_moment", "rolling", "ft lbf"), ("pitch_moment", "pitching", "ft lbf"),
                                ("yaw_moment", "yawing", "ft lbf")]),
    ("Propulsion", [("fuel_flow", "fuel flow", "lbf/s"), ("isp", "specific impulse", "s")]),
    ("Mass properties", [("mass", "mass", "slug"), ("xcg", "c.g. aft of MRC", "ft"), ("Ixx", "Ixx", "slug ft^2"),
                         ("Iyy", "Iyy", "slug ft^2"), ("Izz", "Izz", "slug ft^2")]),
    ("Heating", [("heating_rate", "stagnation heating", "BTU/(ft^2 s)")]),
]


def cmd_model(args):
    import numpy as np

    from .atmosphere import ALT_MAX_FT, US76
    from .frames import body_velocity, quaternion_from_euler
    from .aero.keshmiri import ALPHA_RANGE_DEG, DEFLECTION_RANGE_DEG, MACH_RANGE
    from .vehicles.ghv import WEIGHT_RANGE_LBF, build
    alt = parse_length_ft(args.alt, "--alt")
    _in_range("mach", args.mach, *MACH_RANGE)
    _in_range("alt", alt, 0.0, ALT_MAX_FT, " ft")
    _in_range("alpha", args.alpha, *ALPHA_RANGE_DEG, " deg")
    _in_range("beta", args.beta, -10.0, 10.0, " deg")
    for name in ("right_elevon", "left_elevon", "rudder"):
        _in_range(name.replace("_", "-"), getattr(args, name), *DEFLECTION_RANGE_DEG, " deg")
    _in_range("throttle", args.throttle, 0.0, 1.0)
    _in_range("weight", args.weight, *WEIGHT_RANGE_LBF, " lbf")
    model = build("flat", aero_options=_aero_options(args))
    speed = args.mach * US76(smooth=True)(alt)["speed_of_sound"]
    v_b = np.asarray(body_velocity(speed, args.alpha * DEG, args.beta * DEG)).ravel()
    quat = np.asarray(quaternion_from_euler(0.0, args.alpha * DEG, 0.0)).ravel()
    x = model.state({"u": v_b[0], "v": v_b[1], "w": v_b[2], "q0": quat[0], "q1": quat[1], "q2": quat[2],
                     "q3": quat[3], "altitude": alt, "weight": args.weight})
    u = model.control({"throttle": args.throttle, "right_elevon": args.right_elevon * DEG,
                       "left_elevon": args.left_elevon * DEG, "rudder": args.rudder * DEG})
    y = model.evaluate(x, u)["y"]
    inputs = {"mach": args.mach, "altitude_ft": alt, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "weight_lbf": args.weight, "throttle": args.throttle, "right_elevon_deg": args.right_elevon,
              "left_elevon_deg": args.left_elevon, "rudder_deg": args.rudder}
    if args.json:
        units = {s.name: s.unit for s in model.outputs}
        print(json.dumps({"inputs": inputs, "outputs": y, "units": units, "options": model.info}, indent=2))
        return
    print(f"GHV at Mach {args.mach:g}, {alt:,.0f} ft, alpha {args.alpha:g} deg, beta {args.beta:g} deg, "
          f"weight {args.weight:,.0f} lbf, throttle {args.throttle:g} (wings level, gamma = 0)")
    for title, rows in MODEL_ROWS:
        print(f"\n{title}")
        for key, label, unit in rows:
            print(f"  {label:<22} {y[key]:>16.6g}  {unit}")
    print(f"\naero: {model.info['aero_model']}, control_residuals={model.info['control_residuals']}; "
          f"atmosphere: US76 (smooth)")


def cmd_signals(args):
    if args.vehicle == "wang-stengel":
        from .vehicles.wang_stengel import build as build_ws
        model = build_ws()
    else:
        from .vehicles.ghv import build
        model = build(args.eom)
    for table in (model.states, model.controls, model.params, model.outputs):
        print(f"{table.kind}s ({len(table)}):")
        print(table.describe() if len(table) else "  (none)")
        print()


def _condition_args(p, sweep=False):
    if not sweep:
        p.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number")
        p.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 65kft, 20km (feet by default)")
    p.add_argument("--mode", choices=("level", "climb", "turn", "pullup"), default="level",
                   help="trim mode (default level)")
    p.add_argument("--gamma", type=_finite("gamma"), default=0.0, help="flight-path angle [deg] (climb mode)")
    p.add_argument("--bank", type=_finite("bank"), default=None, help="bank angle [deg] (turn mode)")
    p.add_argument("--turn-rate", type=_finite("turn-rate"), default=None, help="turn rate [deg/s] (turn mode)")
    p.add_argument("--load-factor", type=_finite("load-factor"), default=None, help="load factor (pullup mode)")
    p.add_argument("--weight", type=_finite("weight"), default=250000.0, help="weight [lbf] (default 250,000)")
    p.add_argument("--vehicle", choices=("ghv", "wang-stengel"), default="ghv")
    p.add_argument("--earth", choices=("flat", "spherical"), default="flat",
                   help="GHV equations: flat Earth (default) or spherical rotating Earth (level/climb, heading east "
                        "at the equator: includes the centrifugal relief)")
    p.add_argument("--objective", choices=("min_deflection", "min_fuel"), default="min_deflection",
                   help="picks among redundant controls (default min_deflection)")
    p.add_argument("--residuals", choices=("remove", "keep"), default="remove",
                   help="zero-deflection residuals of the control fits (GHV; default remove)")
    p.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def _model(args):
    if args.vehicle == "wang-stengel":
        from .vehicles.wang_stengel import build as build_ws
        return build_ws()
    from .vehicles.ghv import build
    return build(args.earth, aero_options=_aero_options(args))


def _check_condition(args, mach, alt):
    from .aero.keshmiri import MACH_RANGE
    from .atmosphere import ALT_MAX_FT
    from .vehicles.ghv import WEIGHT_RANGE_LBF
    lo, hi = MACH_RANGE if args.vehicle == "ghv" else (1.0, 30.0)
    _in_range("mach", mach, lo, hi)
    _in_range("alt", alt, 0.0, ALT_MAX_FT, " ft")
    if args.vehicle == "ghv":
        _in_range("weight", args.weight, *WEIGHT_RANGE_LBF, " lbf")
    _in_range("gamma", args.gamma, -30.0, 30.0, " deg")
    if args.bank is not None:
        _in_range("bank", args.bank, -80.0, 80.0, " deg")
    if args.turn_rate is not None:
        _in_range("turn-rate", args.turn_rate, -20.0, 20.0, " deg/s")
    if args.load_factor is not None:
        _in_range("load-factor", args.load_factor, -3.0, 10.0)


def _spec_options(args):
    return {"gamma_rad": args.gamma * DEG, "weight_lbf": args.weight, "objective": args.objective,
            "bank_rad": None if args.bank is None else args.bank * DEG,
            "turn_rate_rad_s": None if args.turn_rate is None else args.turn_rate * DEG,
            "load_factor": args.load_factor}


def _trim(args):
    from .trim import make_spec, solve_trim
    alt = parse_length_ft(args.alt, "--alt")
    _check_condition(args, args.mach, alt)
    model = _model(args)
    spec = make_spec(model, args.mode, args.mach, alt, **_spec_options(args))
    return solve_trim(model, spec)


def _no_trim(args, exc):
    if args.json:
        print(json.dumps(exc.result.to_dict(), indent=2, default=str))
    else:
        print(exc.result.report())
    print(f"ghv: no trim: {'; '.join(exc.result.reasons)}", file=sys.stderr)
    return 3


def _output_path(args, suffixes):
    from pathlib import Path
    if args.output is None:
        return None
    path = Path(args.output)
    if path.suffix.lower() not in suffixes:
        raise GHVInputError(f"-o/--output: {args.output!r} must end in {' or '.join(suffixes)}")
    if not path.parent.exists():
        raise GHVInputError(f"-o/--output: folder {str(path.parent)!r} does not exist")
    return path


def cmd_trim(args):
    from .export import write_json
    from .trim import TrimError
    out = _output_path(args, (".json",))
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    d = res.to_dict()
    if out is not None:
        write_json(d, out)
    print(json.dumps(d, indent=2, default=str) if args.json else res.report())
    return 0


def cmd_linearize(args):
    from .export import linear_model_dict, save_mat, write_json
    from .linearize import linearize
    from .modes import modes, table
    from .trim import TrimError
    out = _output_path(args, (".mat", ".json"))
    split = lambda v: None if v is None else [n.strip() for n in v.split(",") if n.strip()]  # noqa: E731
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    lin = linearize(res, split(args.states), split(args.inputs), split(args.outputs))
    if out is not None:
        (save_mat if out.suffix.lower() == ".mat" else lambda m, p: write_json(linear_model_dict(m), p))(lin, out)
    if args.json:
        print(json.dumps({"trim": res.to_dict(), "linear_model": linear_model_dict(lin)}, indent=2, default=str))
        return 0
    import numpy as np
    print(res.report())
    print(f"\nlinear model: {len(lin.state_names)} states, {len(lin.input_names)} inputs, {len(lin.output_names)} outputs")
    print("  x = [" + ", ".join(f"{n} [{u}]" for n, u in zip(lin.state_names, lin.state_units)) + "]")
    print("  u = [" + ", ".join(f"{n} [{u}]" for n, u in zip(lin.input_names, lin.input_units)) + "]")
    print("  y = [" + ", ".join(f"{n} [{u}]" for n, u in zip(lin.output_names, lin.output_units)) + "]")
    with np.printoptions(precision=4, suppress=False, linewidth=160):
        print("A =\n" + str(lin.A) + "\nB =\n" + str(lin.B))
    print("\nmodes:\n" + table(modes(lin)))
    if out is not None:
        print(f"\nwrote {out}")
    return 0


def _range(text, name):
    try:
        if ":" in text:
            parts = [float(v) for v in text.split(":")]
            if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
                raise ValueError
            n = int(round((parts[1] - parts[0]) / parts[2])) + 1
            return [parts[0] + i * parts[2] for i in range(n)]
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise GHVInputError(f"--{name}: {text!r} is not a list a,b,c or a range start:stop:step") from None


def cmd_sweep(args):
    from .sweep import sweep
    out = _output_path(args, (".csv", ".json"))
    plot = None
    if args.plot:
        from pathlib import Path
        plot = Path(args.plot)
        if plot.suffix.lower() not in (".png", ".pdf", ".svg") or not plot.parent.exists():
            raise GHVInputError(f"--plot: {args.plot!r} must be a .png/.pdf/.svg path in an existing folder")
    machs = _range(args.mach, "mach")
    if (args.alt is None) == (args.qbar is None):
        raise GHVInputError("sweep: give --alt (a Mach x altitude grid) or --qbar (constant dynamic-pressure lines)")
    alts = None if args.alt is None else [parse_length_ft(a, "--alt") for a in args.alt.split(",")] \
        if ":" not in args.alt else _range(args.alt, "alt")
    qbars = None if args.qbar is None else _range(args.qbar, "qbar")
    for m in machs:
        _check_condition(args, m, alts[0] if alts else 0.0)
    for a in alts or []:
        _check_condition(args, machs[0], a)
    for q in qbars or []:
        _in_range("qbar", q, 10.0, 10000.0, " psf")
    model = _model(args)
    total = len(machs) * len(alts or qbars)

    tty = sys.stderr.isatty()

    def progress(done, n):
        if tty:
            print(f"\rtrim {done}/{n}", end="" if done < n else "\n", file=sys.stderr, flush=True)
        elif done == n or done % 50 == 0:
            print(f"trim {done}/{n}", file=sys.stderr, flush=True)

    opts = _spec_options(args)
    res = sweep(model, machs, altitudes_ft=alts, qbars_psf=qbars, mode=args.mode, progress=progress, **opts)
    if out is not None:
        (res.to_csv if out.suffix.lower() == ".csv" else res.to_json)(out)
    if plot is not None:
        res.plot_feasibility(plot) if alts else res.plot_trim_lines(plot)
    if args.json:
        print(json.dumps(res.to_json(), indent=2, default=str))
    else:
        print(f"{res.trimmed} of {total} points trimmed in {res.wall_s:.2f} s ({total / res.wall_s:.0f} trims/s)")
        print(res.to_csv(), end="")
    return 0


def cmd_optimize(args):
    from pathlib import Path

    from .data import ocp_dir
    from .optimal_control import problem_file
    from .optimal_control.driver import run
    from .optimal_control.solve import OCPError
    path = Path(args.file)
    if not path.exists() and (ocp_dir() / args.file).exists():
        path = ocp_dir() / args.file          # a built-in problem by name, e.g. shuttle_reentry.toml
    out = _output_path(args, (".csv", ".json", ".mat"))
    if args.plot and (Path(args.plot).suffix.lower() not in (".png", ".pdf", ".svg") or not Path(args.plot).parent.exists()):
        raise GHVInputError(f"--plot: {args.plot!r} must be a .png/.pdf/.svg path in an existing folder")
    if args.intervals is not None and args.intervals < 1:
        raise GHVInputError(f"--intervals: must be >= 1, got {args.intervals}")
    problem = problem_file.load(path, {"transcription": args.transcription, "intervals": args.intervals})
    progress = not args.quiet
    if progress:
        print(f"optimizing {problem.name} ({path})", file=sys.stderr)
    try:
        result = run(problem, mesh_tolerance=args.mesh_tolerance, progress=progress)
        sol = result.solution
        if progress:
            for k, rd in enumerate(result.rounds):
                print(f"  mesh round {k}: intervals {rd.intervals}, max error {rd.max_error:.2e}", file=sys.stderr)
    except OCPError as exc:
        rep = exc.report
        lines = [f"optimisation failed: IPOPT {rep['status']} after {rep['iterations']} iterations, "
                 f"max violation {rep['max_violation']:.3g}"] + [f"  violated: {v}" for v in rep["violations"]] + \
                [f"  active bounds ({rep['active_bound_count']}): " + "; ".join(rep["active_bounds"][:8])]
        print("\n".join(lines))
        if args.keep_last_iterate:
            _write_solution(exc.solution, out, args.plot, problem)
            print("ghv: kept the last iterate, marked as not converged", file=sys.stderr)
        print(f"ghv: no solution: IPOPT {rep['status']}", file=sys.stderr)
        return 3
    _write_solution(sol, out, args.plot, problem)
    if args.json:
        print(json.dumps(sol.summary(), indent=2, default=str))
        return 0
    fs = sol.final_state()
    value, unit = sol.objective, sol.summary()["objective_unit"]
    if unit == "rad":
        value, unit = value * RAD2DEG, "deg"
    print(f"{problem.name}: {sol.status}, objective {value:.8g} {unit} "
          f"({sol.problem.objective.sense} {sol.problem.objective.name or sol.problem.objective.kind})")
    print(f"  final time {sol.final_time_s:.4f} s, {sol.iterations} IPOPT iterations, {sol.nodes} nodes, "
          f"solve {sol.solve_wall_s:.3f} s (+ {sol.build_wall_s:.3f} s to build)")
    m = sol.phases[-1].model
    for name, v in fs.items():
        unit = m.states[name].unit
        print(f"  {name:<12} {v * RAD2DEG if unit == 'rad' else v:>14.6g} {'deg' if unit == 'rad' else unit}")
    summary = sol.summary()
    if "fuel_used_lbf" in summary:
        print(f"  fuel used {summary['fuel_used_lbf']:.6g} lbf")
    if len(sol.phases) > 1:                   # where the phases (e.g. engine modes) hand over
        for ph in summary["phases"]:
            mach = f", Mach {ph['mach_start']:.4g} -> {ph['mach_end']:.4g}" if "mach_start" in ph else ""
            print(f"  phase {ph['name']}: t {ph['t0_s']:.2f} -> {ph['tf_s']:.2f} s{mach}")
    for label, f in (("written", out), ("plot", args.plot)):
        if f:
            print(f"  {label}: {f}")
    return 0


def _write_solution(sol, out, plot, problem):
    if out is not None:
        {".csv": sol.to_csv, ".json": sol.to_json, ".mat": sol.to_mat}[out.suffix.lower()](out)
    if plot:
        sol.plot(plot, corridor_psf=problem.corridor_psf)


def make_parser():
    p = _Parser(prog="ghv", description="Flight dynamics of the NASA winged-cone Generic Hypersonic Vehicle "
                                        "(CasADi). Angles in degrees at the command line.")
    p.add_argument("--version", action="version", version=f"ghv_casadi {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    a = sub.add_parser("aero", help="the six aerodynamic coefficients about the moment reference centre")
    a.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (0.3-24.2)")
    a.add_argument("--alpha", type=_finite("alpha"), required=True, help="angle of attack [deg] (-1 to 12)")
    a.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    a.add_argument("--right-elevon", type=_finite("right-elevon"), default=0.0, help="[deg], TE up positive")
    a.add_argument("--left-elevon", type=_finite("left-elevon"), default=0.0, help="[deg], TE up positive")
    a.add_argument("--rudder", type=_finite("rudder"), default=0.0, help="[deg], TE left positive")
    a.add_argument("--tables", action="store_true", help="use the tabulated form at the NASA breakpoints")
    a.add_argument("--residuals", choices=("remove", "keep"), default="remove",
                   help="zero-deflection residuals of the control fits (default remove)")
    a.add_argument("--json", action="store_true", help="machine-readable output")
    a.set_defaults(func=cmd_aero)

    m = sub.add_parser("model", help="forces, moments, thrust, fuel flow and mass properties at a flight condition")
    m.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (0.3-24.2)")
    m.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 20km (feet by default)")
    m.add_argument("--alpha", type=_finite("alpha"), default=2.0, help="angle of attack [deg] (default 2)")
    m.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    m.add_argument("--weight", type=_finite("weight"), default=250000.0, help="weight [lbf] (default 250,000)")
    m.add_argument("--throttle", type=_finite("throttle"), default=0.5, help="throttle PLA 0-1 (default 0.5)")
    m.add_argument("--right-elevon", type=_finite("right-elevon"), default=0.0, help="[deg]")
    m.add_argument("--left-elevon", type=_finite("left-elevon"), default=0.0, help="[deg]")
    m.add_argument("--rudder", type=_finite("rudder"), default=0.0, help="[deg]")
    m.add_argument("--residuals", choices=("remove", "keep"), default="remove")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_model)

    t = sub.add_parser("trim", help="trim the vehicle at a flight condition (one NLP, IPOPT)")
    _condition_args(t)
    t.add_argument("-o", "--output", help="also write the trim as JSON to this file")
    t.set_defaults(func=cmd_trim)

    lz = sub.add_parser("linearize", help="trim, then the exact linear model (A, B, C, D) and its modes")
    _condition_args(lz)
    lz.add_argument("-o", "--output", help="write the linear model: .mat (MATLAB/Octave) or .json")
    lz.add_argument("--states", help="comma-separated state names (default: seed 000's set)")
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
    sw.set_defaults(func=cmd_sweep)

    o = sub.add_parser("optimize", help="solve a trajectory optimisation problem file (ocp/*.toml)")
    o.add_argument("file", help="problem file (TOML); a name in the installed ocp/ folder also works")
    o.add_argument("-o", "--output", help="write the solution: .csv (dense samples), .json or .mat")
    o.add_argument("--plot", help="write a figure of states, controls, dynamic pressure, altitude vs Mach")
    o.add_argument("--transcription", choices=("trapezoidal", "hermite_simpson", "radau"), help="override the file's")
    o.add_argument("--intervals", type=int, help="override the file's number of intervals")
    o.add_argument("--mesh-tolerance", type=float, help="refine the mesh to this scaled error")
    o.add_argument("--keep-last-iterate", action="store_true", help="on failure, still write the last iterate")
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")
    o.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    o.set_defaults(func=cmd_optimize)

    s = sub.add_parser("signals", help="list a model's states, controls, parameters and outputs with units")
    s.add_argument("--vehicle", choices=("ghv", "wang-stengel"), default="ghv")
    s.add_argument("--eom", choices=("flat", "spherical", "point_mass"), default="flat")
    s.set_defaults(func=cmd_signals)
    return p


def main(argv=None):
    from .trim import TrimError
    try:
        args = make_parser().parse_args(argv)
        return args.func(args) or 0
    except TrimError as exc:   # a trim failing where a command did not expect it
        print(f"ghv: no trim: {'; '.join(exc.result.reasons)}", file=sys.stderr)
        return 3
    except GHVInputError as exc:
        print(f"ghv: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
