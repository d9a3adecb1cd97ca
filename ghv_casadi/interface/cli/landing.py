"""``ghv landing``: the landing roll from touchdown to a stop (distance, time, deceleration)."""
from ...units import DEG, FT_S_PER_KT
from .common import _finite, _in_range
from .outputs import _output_path
from .takeoff import _print_roll, _roll_output_args, _tail_strike_deg, _write_roll


def cmd_landing(args):
    from ...analysis.ground_roll import landing_roll
    from ...vehicles import build
    from .. import plots
    out = _output_path(args.output, (".csv", ".json"))
    plot = _output_path(args.plot, plots.FIGURE_SUFFIXES, "--plot")
    _in_range("brake", args.brake, 0.0, 1.0)
    _in_range("runway", args.runway, 100.0, 100000.0, " ft")
    _in_range("hold", args.hold, 0.0, 60.0, " s")
    _in_range("derotation-rate", args.derotation_rate, 0.1, 20.0, " deg/s")
    if args.touchdown_speed is not None:
        _in_range("touchdown-speed", args.touchdown_speed, 1.0, 1000.0, " kt")
    model = build(args.vehicle)
    speed = None if args.touchdown_speed is None else args.touchdown_speed * FT_S_PER_KT
    res = landing_roll(model, args.weight, touchdown_speed_ft_s=speed,
                       touchdown_alpha_rad=None if args.touchdown_alpha is None else args.touchdown_alpha * DEG,
                       hold_s=args.hold, derotation_rate_rad_s=args.derotation_rate * DEG, brake=args.brake,
                       runway_ft=args.runway)
    summary = {"weight_lbf": args.weight, "brake": args.brake, **res.summary(),
               "tail_strike_deg": _tail_strike_deg(model), "model": model.name}
    if res.stopped:                    # otherwise exit 3: the report, no file
        _write_roll(out, summary, res)
        if plot is not None:
            from .outputs import _written
            _written(plots.save(plots.landing(res), plot))
    else:
        out = plot = None
    from ..report import landing_report
    _print_roll(args, summary, "stopped" if res.stopped else "failed", landing_report, out, plot)
    return 0 if res.stopped else 3


def register(sub, model=None):
    """Add ``landing`` to the subcommands ``sub``."""
    from ...vehicles import DEFAULT_GROUND_VEHICLE
    t = sub.add_parser("landing", help="the landing roll from touchdown to a stop on a sea-level runway: distance, "
                                       "time, braking")
    t.add_argument("--vehicle", default=DEFAULT_GROUND_VEHICLE,
                   help=f"a ground-roll model (default {DEFAULT_GROUND_VEHICLE})")
    t.add_argument("--weight", type=_finite("weight"), default=140000.0,
                   help="weight at touchdown [lbf] (default 140,000, the empty weight)")
    t.add_argument("--touchdown-speed", type=_finite("touchdown-speed"), default=None,
                   help="touchdown speed [kt] (default: where the wings alone carry the weight at the attitude)")
    t.add_argument("--touchdown-alpha", type=_finite("touchdown-alpha"), default=None,
                   help="pitch attitude at touchdown [deg] (default the tail strike or the aero data's 12 deg, the "
                        "smaller, less 0.5 deg)")
    t.add_argument("--hold", type=_finite("hold"), default=2.0, help="attitude held after touchdown [s] (default 2)")
    t.add_argument("--derotation-rate", type=_finite("derotation-rate"), default=2.0,
                   help="nose-down pitch rate [deg/s] (default 2)")
    t.add_argument("--brake", type=_finite("brake"), default=1.0,
                   help="braking from the nose wheel's touchdown, 0..1 of the braking friction (default 1)")
    _roll_output_args(t)
    t.set_defaults(func=cmd_landing)
