"""``ghv simulate``: a scenario file flown, audited and written."""
import json
import sys

from .outputs import _audit_exit, _output_path, _print_files, _time_progress, _written


def cmd_simulate(args):
    from ...analysis.audit import simulation_audit as sim_audit
    from .. import plots, scenario_file
    from ..export import simulation_summary, write_simulation
    from ..report import audit_dict, audit_report
    out = _output_path(args.output, (".csv", ".json", ".mat"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    scenario = scenario_file.load(args.file)
    progress = close = None
    if not args.quiet:
        print(f"simulating {scenario.name} ({scenario.path}): {scenario.duration_s:g} s, {scenario.method}",
              file=sys.stderr)
        progress, close = _time_progress("")
    sim = scenario.run(progress=progress)
    if close is not None:
        close()
    if out is not None:
        _written(write_simulation(sim, out, scenario))
    if plot is not None:
        _written(plots.save(plots.simulation(sim, scenario.name), plot))
    audit = sim_audit(sim, scenario.name)
    summary = {**simulation_summary(sim, scenario), "audit": audit_dict(audit)}
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
        return _audit_exit(audit, args)
    from ..report import simulation_report
    print("\n".join(simulation_report(scenario.name, sim, summary) + audit_report(audit)))
    _print_files(out, plot)
    return _audit_exit(audit, args)


def register(sub, model=None):
    """Add ``simulate`` to the subcommands ``sub``."""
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
