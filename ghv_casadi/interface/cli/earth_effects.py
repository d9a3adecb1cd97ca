"""``ghv earth-effects``: the Earth's rotation and curvature terms against gravity."""
import json

from ...errors import GHVInputError
from ...units import DEG
from .common import (
    _altitudes,
    _finite,
    _in_range,
    _range,
)
from .outputs import _output_path, _print_files, _written


def cmd_earth_effects(args):
    from ...analysis.earth_effects import COLUMNS, earth_effects
    from .. import plots
    out = _output_path(args.output, (".csv", ".json"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    machs = _range(args.mach, "mach")
    if any(m < 0 or m > 40 for m in machs):
        raise GHVInputError(f"--mach: {args.mach!r}: Mach numbers must lie in 0..40")
    alts = _altitudes(args.alt)
    from ...physics.atmosphere import ALT_MAX_FT
    for h in alts:
        _in_range("alt", h, 0.0, ALT_MAX_FT, " ft")
    lat, hdg = args.latitude * DEG, args.heading * DEG
    _in_range("latitude", args.latitude, -90.0, 90.0, " deg")
    rows = earth_effects(machs, alts, lat, hdg)
    doc = {"latitude_deg": args.latitude, "heading_deg": args.heading, "rows": rows}
    if out is not None:
        if out.suffix.lower() == ".json":
            from ..export import write_json
            _written(write_json(doc, out))
        else:
            from ..export import write_text
            lines = [",".join(COLUMNS)] + [",".join(repr(r[c]) for c in COLUMNS) for r in rows]
            _written(write_text("\n".join(lines) + "\n", out))
    if plot is not None:
        _written(plots.save(plots.earth_effects(rows), plot))
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    from ..report import earth_effects_report
    print("\n".join(earth_effects_report(rows, args.latitude, args.heading)))
    _print_files(out, plot)
    return 0


def register(sub, model=None):
    """Add ``earth-effects`` to the subcommands ``sub``."""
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
