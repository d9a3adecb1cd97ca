"""``ghv montecarlo``: Monte Carlo dispersions of a trim or of an optimal trajectory."""
import json

from ...errors import GHVInputError
from .common import (
    MAX_SAMPLES,
)
from .outputs import _output_path, _print_files, _written


def cmd_montecarlo(args):
    from ...scale.montecarlo import run_montecarlo, summarize
    from .. import montecarlo_file, plots
    from ..export import rows_csv, write_json, write_text
    from ..report import montecarlo_report
    out = _output_path(args.output, (".csv", ".json", ".parquet"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    if args.resume and (out is None or out.suffix.lower() != ".parquet"):
        raise GHVInputError("--resume: needs -o FILE.parquet (the file whose parts an interrupted run left)")
    from ...scale.runner import check_workers, scheduler_from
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
        _written(plots.save(plots.montecarlo(rows, mc.name, mc.metadata()), plot))
    summary = summarize(rows, columns)
    doc = {"status": "done", "montecarlo": mc.name, "kind": mc.kind, "seed": mc.seed, "run": stats,
           "summary": summary}
    if args.json:
        print(json.dumps(doc, indent=2, default=str))
        return 0
    print("\n".join(montecarlo_report(mc, stats, summary)))
    _print_files(out, plot)
    return 0


def register(sub, model=None):
    """Add ``montecarlo`` to the subcommands ``sub``."""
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
