"""``ghv takeoff``: the take-off ground roll from rest to lift-off (field length, speeds, propellant)."""
import json

from ...units import DEG, FT_S_PER_KT
from .common import _finite, _in_range
from .outputs import _output_path, _print_files, _written


def cmd_takeoff(args):
    from ...analysis.ground_roll import takeoff
    from ...vehicles import build
    from .. import plots
    out = _output_path(args.output, (".csv", ".json"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    _in_range("throttle", args.throttle, 0.0, 1.0)
    _in_range("runway", args.runway, 100.0, 100000.0, " ft")
    if args.rotation_speed is not None:
        _in_range("rotation-speed", args.rotation_speed, 1.0, 1000.0, " kt")
    if args.rotation_rate is not None:
        _in_range("rotation-rate", args.rotation_rate, 0.1, 20.0, " deg/s")
    options = {} if args.propulsion is None else {"propulsion": {"model": args.propulsion}}
    model = build(args.vehicle, **options)
    res = takeoff(model, args.weight, {"throttle": args.throttle},
                  rotation_speed_ft_s=None if args.rotation_speed is None else args.rotation_speed * FT_S_PER_KT,
                  rotation_alpha_rad=None if args.rotation_alpha is None else args.rotation_alpha * DEG,
                  rotation_rate_rad_s=(3.0 if args.rotation_rate is None else args.rotation_rate) * DEG,
                  runway_ft=args.runway)
    summary = {"weight_lbf": args.weight, "throttle": args.throttle, **res.summary(),
               "tail_strike_deg": _tail_strike_deg(model),
               "model": model.name}
    if not res.lifted_off:            # exit 3 as a failed trim or optimisation: the report, no file
        out = plot = None
    _write_roll(out, summary, res)
    if plot is not None:
        _written(plots.save(plots.takeoff(res), plot))
    from ..report import takeoff_report
    _print_roll(args, summary, "lifted off" if res.lifted_off else "failed", takeoff_report, out, plot)
    return 0 if res.lifted_off else 3


def _tail_strike_deg(model):
    """The vehicle's tail-strike angle [deg], or None if it gives none."""
    tail = getattr(model.vehicle, "tail_strike_rad", None)
    return None if tail is None else tail / DEG


def _print_roll(args, summary, status, report, out, plot):
    """The roll's summary: one JSON object (``--json``) or the report and the files written."""
    if args.json:
        print(json.dumps({"status": status, **summary}, indent=2, default=str))
    else:
        print("\n".join(report(summary)))
        _print_files(out, plot)


def _write_roll(out, summary, res):
    """``out`` (None, .csv: the trajectory, .json: summary and trajectory), atomically."""
    if out is None:
        return
    rows = _rows(res)
    if out.suffix.lower() == ".json":
        from ..export import write_json
        _written(write_json({**summary, "trajectory": rows}, out))
    else:
        from ..export import write_text
        cols = list(rows[0])
        lines = [",".join(cols)] + [",".join(repr(float(r[c])) for c in cols) for r in rows]
        _written(write_text("\n".join(lines) + "\n", out))


def _rows(res):
    """The roll's trajectory as rows of edge-unit columns (a take-off or a landing)."""
    m = res.model
    iv, ix, iw = (m.states.index(n) for n in ("velocity", "distance", "weight"))
    cols = {"t_s": res.t, "distance_ft": res.x[:, ix], "velocity_kt": res.x[:, iv] / FT_S_PER_KT,
            "weight_lbf": res.x[:, iw],
            "alpha_deg": res.u[:, m.controls.index("alpha")] / DEG}
    if "brake" in m.controls:
        cols["brake"] = res.u[:, m.controls.index("brake")]
    for name in ("mach", "lift", "drag", "thrust", "normal_force", "friction", "fuel_flow"):
        sig = m.outputs[name]
        unit = sig.unit.replace("/", "_per_")
        cols[name if unit == "-" else f"{name}_{unit}"] = res.y[:, m.outputs.index(name)]
    return [{k: float(v[i]) for k, v in cols.items()} for i in range(len(res.t))]


def register(sub, model=None):
    """Add ``takeoff`` to the subcommands ``sub``."""
    t = sub.add_parser("takeoff", help="the take-off ground roll from rest to lift-off on a sea-level runway: field "
                                       "length, rotation and lift-off speeds, propellant")
    from ...vehicles import DEFAULT_GROUND_VEHICLE
    t.add_argument("--vehicle", default=DEFAULT_GROUND_VEHICLE,
                   help=f"a ground-roll model: states distance, velocity, weight; output normal_force (default "
                        f"{DEFAULT_GROUND_VEHICLE})")
    t.add_argument("--propulsion", metavar="NAME", default=None,
                   help="engine model by name (default the vehicle's; it needs static thrust)")
    t.add_argument("--weight", type=_finite("weight"), default=300000.0, help="weight at brake release [lbf] "
                   "(default 300,000, the gross weight)")
    t.add_argument("--throttle", type=_finite("throttle"), default=1.0, help="throttle (PLA 0..1, default 1)")
    t.add_argument("--rotation-speed", type=_finite("rotation-speed"), default=None,
                   help="rotation speed V_R [kt] (default: the rotation reaches its attitude at the lift-off "
                        "speed there)")
    t.add_argument("--rotation-alpha", type=_finite("rotation-alpha"), default=None,
                   help="pitch attitude of the rotation [deg] (default the tail strike or the aero data's 12 deg, "
                        "the smaller, less 0.5 deg)")
    t.add_argument("--rotation-rate", type=_finite("rotation-rate"), default=None,
                   help="pitch rate of the rotation [deg/s] (default 3)")
    _roll_output_args(t)
    t.set_defaults(func=cmd_takeoff)


def _roll_output_args(t):
    """The runway commands' runway length and output flags."""
    t.add_argument("--runway", type=_finite("runway"), default=30000.0, help="runway length [ft] (default 30,000)")
    t.add_argument("-o", "--output", help="write the roll: .csv (the trajectory) or .json (summary and trajectory)")
    t.add_argument("--plot", help="write the figure (.png, .pdf, .svg)")
    t.add_argument("--json", action="store_true", help="machine-readable output")
