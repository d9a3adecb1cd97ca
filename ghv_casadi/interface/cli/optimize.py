"""``ghv optimize``: a trajectory problem file solved, audited and written."""
import json
import math
import sys

from ...errors import GHVInputError
from .common import _option_arg, _propulsion_arg, _vehicle_options
from .outputs import _audit_exit, _keep_written, _output_path, _print_files, _say, _written

#: the largest interval error (scaled) of a solution not reported as coarse, without a mesh tolerance
COARSE_MESH_ERROR = 1e-3


def cmd_optimize(args):
    from ...core.interrupt import Interrupted
    from ...optimal_control.driver import run
    from ...optimal_control.nlp import OCPError, check_size
    from ...optimal_control.transcription import TRANSCRIPTIONS
    from .. import plots, problem_file
    from ..report import audit_dict, audit_report, ocp_failure_report, solution_report
    path = problem_file.resolve(args.file)      # a built-in problem by name also works
    if args.transcription is not None and args.transcription not in TRANSCRIPTIONS:
        raise GHVInputError(f"--transcription: {args.transcription!r} is not one of {', '.join(TRANSCRIPTIONS)}")
    out = _output_path(args.output, (".csv", ".json", ".mat"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    if args.intervals is not None and args.intervals < 1:
        raise GHVInputError(f"--intervals: must be >= 1, got {args.intervals}")
    if args.mesh_tolerance is not None and not (math.isfinite(args.mesh_tolerance) and args.mesh_tolerance > 0):
        raise GHVInputError(f"--mesh-tolerance: must be a positive number, got {args.mesh_tolerance}")
    problem = problem_file.load(path, {"transcription": args.transcription, "intervals": args.intervals},
                                options=_vehicle_options(args))
    check_size(problem, args.allow_large, "--allow-large")     # before any work and any output
    progress = not args.quiet
    if progress:
        print(f"optimizing {problem.name} ({path})", file=sys.stderr)
    try:
        result = run(problem, mesh_tolerance=args.mesh_tolerance, progress=progress, allow_large=args.allow_large,
                     grid_sequencing=not args.no_grid_sequencing)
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
            _keep_written()           # kept on purpose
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


def _write_solution(sol, out, plot):
    from .. import plots
    from ..export import write_solution
    if out is not None:
        _written(write_solution(sol, out))
    if plot is not None:
        _written(plots.save(plots.solution(sol), plot))


def register(sub, model=None):
    """Add ``optimize`` to the subcommands ``sub``."""
    o = sub.add_parser("optimize", help="solve a trajectory optimisation problem file (ocp/*.toml)")
    o.add_argument("file", help="problem file (TOML); a name in the installed ocp/ folder also works")
    o.add_argument("-o", "--output", help="write the solution: .csv (dense samples), .json or .mat")
    o.add_argument("--plot", help="write a figure of states, controls, dynamic pressure, altitude vs Mach")
    o.add_argument("--transcription", help="override the file's: a registered transcription (built in: "
                   "trapezoidal, hermite_simpson, radau; any Transcription subclass defined before the run)")
    o.add_argument("--intervals", type=int, help="override the file's number of intervals")
    o.add_argument("--mesh-tolerance", type=float, help="refine the mesh to this scaled error")
    o.add_argument("--no-grid-sequencing", action="store_true",
                   help="start a fine mesh (> 60 intervals) from the default guess, not from a coarse solution")
    o.add_argument("--keep-last-iterate", action="store_true",
                   help="on failure or Ctrl-C, still write the last iterate (marked as not converged)")
    o.add_argument("--allow-large", action="store_true",
                   help="build NLPs above the limit of 200,000 variables (memory and time grow with them)")
    _propulsion_arg(o)
    _option_arg(o)
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")
    o.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    o.add_argument("--aero-calibration", choices=("none", "wind_tunnel"),
                   help="the vehicle's aerodynamic calibration option (its 'calibration'): 'none' or 'wind_tunnel' "
                        "(docs/admissibility.md); shorthand for --option calibration=NAME")
    o.add_argument("--strict", action="store_true",
                   help="exit 4 when the admissibility audit of the optimum fails (docs/cli.md#the-audit)")
    o.set_defaults(func=cmd_optimize)
