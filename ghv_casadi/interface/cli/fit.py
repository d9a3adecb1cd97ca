"""``ghv fit``: aerodynamic tables fitted into a coefficient file."""
import json
import sys
from pathlib import Path

from ...errors import GHVInputError
from .common import (
    _model,
    _names,
    _vehicle_args,
)
from .outputs import _output_path, _written


def cmd_fit(args):
    from .. import plots
    from ..export import write_json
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
    from ..report import fit_report
    print("\n".join(fit_report(reports, args.select, args.max_order, len(fit.tables), fit.missing, out)))
    return 0


def register(sub, model=None):
    """Add ``fit`` to the subcommands ``sub``."""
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
