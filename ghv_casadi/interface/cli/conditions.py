"""The flight condition of ``ghv trim``, ``linearize`` and ``sweep``: its flags, their checks against the
vehicle's ranges, the trim it makes."""
import json

from ...units import DEG, parse_length_ft
from .common import (
    _check,
    _finite,
    _model,
    _vehicle_args,
)
from .outputs import _say


def _condition_args(p, sweep=False):
    if not sweep:
        p.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number")
        p.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 65kft, 20km (feet by default)")
    p.add_argument("--mode", default="level", help="trim mode: level (default), climb, turn, pullup, or another "
                                                   "the vehicle knows")
    p.add_argument("--gamma", type=_finite("gamma"), default=0.0, help="flight-path angle [deg] (climb mode)")
    p.add_argument("--bank", type=_finite("bank"), default=None, help="bank angle [deg] (turn mode)")
    p.add_argument("--turn-rate", type=_finite("turn-rate"), default=None, help="turn rate [deg/s] (turn mode)")
    p.add_argument("--load-factor", type=_finite("load-factor"), default=None, help="load factor (pullup mode)")
    p.add_argument("--weight", type=_finite("weight"), default=None,
                   help="weight [lbf] (default: the vehicle's)")
    _vehicle_args(p)
    p.add_argument("--objective", choices=("min_deflection", "min_fuel"), default="min_deflection",
                   help="picks among redundant controls (default min_deflection)")
    p.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def _check_condition(vehicle, args, mach, alt):
    _check(vehicle, "mach", "mach", mach)
    _check(vehicle, "altitude_ft", "alt", alt, " ft")
    if args.weight is not None:
        _check(vehicle, "weight_lbf", "weight", args.weight, " lbf")
    _check(vehicle, "gamma_deg", "gamma", args.gamma, " deg")
    if args.bank is not None:
        _check(vehicle, "bank_deg", "bank", args.bank, " deg")
    if args.turn_rate is not None:
        _check(vehicle, "turn_rate_deg_s", "turn-rate", args.turn_rate, " deg/s")
    if args.load_factor is not None:
        _check(vehicle, "load_factor", "load-factor", args.load_factor)


def _spec_options(args):
    return {"gamma_rad": args.gamma * DEG, "weight_lbf": args.weight, "objective": args.objective,
            "bank_rad": None if args.bank is None else args.bank * DEG,
            "turn_rate_rad_s": None if args.turn_rate is None else args.turn_rate * DEG,
            "load_factor": args.load_factor}


def _trim(args):
    from ...analysis.trim import make_spec, solve_trim
    alt = parse_length_ft(args.alt, "--alt")
    model = _model(args)
    _check_condition(model.vehicle, args, args.mach, alt)
    spec = make_spec(model, args.mode, args.mach, alt, **_spec_options(args))
    return solve_trim(model, spec)


def _no_trim(args, exc):
    from ..report import trim_report
    if args.json:
        from ..export import trim_dict
        print(json.dumps(trim_dict(exc.result), indent=2, default=str))
    else:
        print(trim_report(exc.result))
    _say(f"ghv: no trim: {'; '.join(exc.result.reasons)}")
    return 3

