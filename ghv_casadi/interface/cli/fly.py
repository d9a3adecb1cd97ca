"""``ghv fly``: a trajectory problem solved, then its plan flown with the rotating-Earth 6-DOF
(:func:`~ghv_casadi.optimal_control.flight.fly_solution`), with or without the path-tracking guidance;
the flight written beside the plan."""
import json
import sys

from ...errors import GHVInputError
from .outputs import _output_path, _print_files, _say, _time_progress, _written


def _flight_settings(args):
    """(problem path, {guidance, schedule, altitude, dt_s}, the flight file or None): a flight file's
    settings with the flags given on the command line over them, or a problem file's with the flags."""
    from .. import flight_file, problem_file
    path = problem_file.resolve(args.file)
    if not path.is_file():
        path = flight_file.resolve(args.file)           # a shipped flight file, by its name in scenarios/
    ff = flight_file.load(path) if path.is_file() and flight_file.is_flight_file(path) else None
    chosen = flight_file.defaults()
    if ff is not None:
        chosen.update(guidance=ff.guidance, schedule=ff.schedule, altitude=ff.altitude, dt_s=ff.dt_s)
    flags = {"guidance": args.guidance, "schedule": args.schedule, "altitude": args.altitude, "dt_s": args.step}
    chosen.update({k: v for k, v in flags.items() if v is not None})

    def fail(key, reason):
        flag = "--step" if key == "step" else f"--{key}"
        raise GHVInputError(f"{flag}: {reason}")
    flight_file.check_choices(chosen, fail)
    return (ff.problem if ff is not None else path), chosen, ff


def cmd_fly(args):
    from ...optimal_control.driver import run
    from ...optimal_control.flight import fly_solution
    from ...optimal_control.nlp import OCPError
    from ...vehicles import flight_model_for
    from .. import plots, problem_file
    from ..export import write_flight
    path, chosen, ff = _flight_settings(args)
    out = _output_path(args.output, (".csv", ".json"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    guided = chosen["guidance"] != "none"
    problem = problem_file.load(path)
    m0 = problem.phases[0].model
    if any(ph.model is not m0 for ph in problem.phases):
        raise GHVInputError(f"{path}: its phases fly different models; ghv fly flies a plan of one point-mass "
                            f"model (the first phase's: {m0.name})")
    m6 = flight_model_for(m0)
    progress = not args.quiet
    if progress:
        print(f"solving {problem.name} ({path}), then flying its plan in 6-DOF", file=sys.stderr)
    try:
        sol = run(problem, progress=progress).solution
    except OCPError as exc:
        _say(f"ghv: no plan to fly: IPOPT {exc.report['status']}")
        return 3
    flight_progress, close = _time_progress("flying: ") if progress else (None, None)
    chk = fly_solution(sol, m6, dt_s=chosen["dt_s"], guidance=chosen["guidance"] if guided else None,
                       schedule=chosen["schedule"], altitude=chosen["altitude"], progress=flight_progress)
    if close is not None:
        close()
    if out is not None:
        _written(write_flight(chk, out))
    if plot is not None:
        _written(plots.save(plots.flight_check(chk, title=f"{problem.name} flown in 6-DOF "
                                                           f"({'TV-LQR guidance' if chk.tracker else 'alpha hold'})"),
                            plot))
    summary = {"problem": problem.name, **({"flight_file": ff.name} if ff is not None else {}),
               "guidance": chosen["guidance"], "schedule": chosen["schedule"], "altitude": chosen["altitude"],
               "step_s": chosen["dt_s"], **chk.summary()}
    if chk.tracker is not None:
        summary["guidance_max_real_eigenvalue_1_s"] = chk.tracker.design.max_real_eigenvalue
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
    else:
        dev = summary["max_deviation"]
        lines = [f"{problem.name} flown in 6-DOF ({'TV-LQR guidance' if chk.tracker else 'alpha hold only'}): "
                 f"{summary['status']}{': ' + summary['stop_reason'] if summary['stop_reason'] else ''}",
                 f"  flown {summary['flown_s']:.1f} of the plan's {summary['plan_s']:.1f} s; the run "
                 f"{summary['wall_s']:.2f} s of wall time",
                 f"  largest deviation from the plan: altitude {dev['altitude_ft']:,.0f} ft, Mach {dev['mach']:.3f}, "
                 f"dynamic pressure {dev['dynamic_pressure_psf']:.1f} psf, alpha {dev['alpha_deg']:.2f} deg",
                 f"  surfaces: peak {summary['peak_surface_deg']:.1f} deg"
                 + (f", first at a limit at {summary['surface_saturation_s']:.2f} s"
                    if summary["surface_saturation_s"] is not None else ", never at a limit")]
        c = summary["corridor"]
        if c:
            low = "-" if c["min_psf"] is None else f"{c['min_psf']:.0f}"      # None: never at the corridor's floor
            lines.append(f"  dynamic pressure {low}-{c['max_psf']:.0f} psf against the corridor "
                         f"{c['lower_psf']:.0f}-{c['upper_psf']:.0f}: {'held' if c['inside'] else 'LEFT'}")
        if chk.tracker is not None:
            lines.append(f"  guidance: closed-loop eigenvalues along the plan at most "
                         f"{summary['guidance_max_real_eigenvalue_1_s']:.3g} 1/s (real part)")
        print("\n".join(lines))
        _print_files(out, plot)
    return 0


def register(sub, model=None):
    """Add ``fly`` to the subcommands ``sub``."""
    f = sub.add_parser("fly", help="solve a trajectory problem file and fly its plan with the 6-DOF")
    f.add_argument("file", help="problem file (TOML) of a point-mass plan whose vehicle has a 6-DOF model (a name "
                                "in the installed ocp/ folder), or a flight file naming one and how to fly it "
                                "(scenarios/fly_*.toml); the flags below override a flight file's settings")
    f.add_argument("--guidance", default=None,
                   help="tvlqr (default: the path-tracking guidance, docs/simulation.md) or none (the alpha hold "
                        "alone)")
    f.add_argument("--schedule", default=None,
                   help="the guidance's plan clock: time (default) or energy (paced by the vehicle's energy: a "
                        "slower vehicle flies the path late)")
    f.add_argument("--altitude", default=None,
                   help="what the guidance's altitude loop flies: geometric (default) or density (the plan's air "
                        "density: its dynamic pressure in a denser or thinner atmosphere)")
    f.add_argument("--step", type=float, default=None, help="RK4 step [s] (default 0.01)")
    f.add_argument("-o", "--output", help="write the flight beside the plan: .csv or .json")
    f.add_argument("--plot", help="write a figure of the flight against the plan")
    f.add_argument("--quiet", action="store_true", help="no progress on stderr")
    f.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    f.set_defaults(func=cmd_fly)
