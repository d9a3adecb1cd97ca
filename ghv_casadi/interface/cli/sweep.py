"""``ghv sweep``: trims over a grid or along dynamic-pressure lines, serially or on Dask."""
import json
import math
import sys

from ...errors import GHVInputError
from ...units import parse_length_ft
from .common import (
    MAX_SWEEP_POINTS,
    _in_range,
    _model,
    _range,
    _vehicle_options,
)
from .conditions import _check_condition, _condition_args, _spec_options
from .outputs import _output_path, _written


def cmd_sweep(args):
    from .. import plots
    from ..export import sweep_csv, sweep_dict, write_sweep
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
        from ...scale.runner import check_workers, scheduler_from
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

    from ...core.progress import ProgressLine
    line = ProgressLine(sys.stderr)

    def progress(done, n):
        line.show(f"trim {done}/{n}", final=done == n)

    if scaled:
        return _sweep_scaled(args, model, machs, alts, qbars, out, plot, total)
    from ...analysis.sweep import sweep  # (scipy: imported only once the input is checked)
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
    from ...analysis.sweep import SweepResult
    from ...scale.sweep import distributed_sweep
    from .. import plots
    from ..export import sweep_csv, sweep_dict, write_sweep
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
    res = SweepResult.from_edge_rows(model, rows, "grid" if alts else "corridor", stats["wall_s"])
    if spread is not None:
        if not any(lin is not None for lin in lins):
            raise GHVInputError("--modes-plot: no point of the grid trimmed")
        _written(plots.save(plots.mode_spread([lin for lin in lins if lin is not None]), spread))
    if family is not None:
        from ..export import save_sweep_mat
        lines = ("altitude", alts) if alts else ("dynamic_pressure", qbars)
        stats["linear_models_written"] = save_sweep_mat(lins, res.table, machs, lines[1], lines[0], family)
        _written(family)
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


def register(sub, model=None):
    """Add ``sweep`` to the subcommands ``sub``."""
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
