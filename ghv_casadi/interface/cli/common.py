"""Shared by the commands: the parser class, number and range parsing, the vehicle's flags and options, its
controls as flags."""
import argparse
import math
from pathlib import Path

from ...core.signals import edge_unit
from ...errors import GHVInputError
from ...units import parse_length_ft


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise GHVInputError(message)


def _finite(name):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name}: {text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name}: must be finite, got {text!r}")
        return v
    return conv


def _in_range(name, value, lo, hi, unit=""):
    if not lo <= value <= hi:
        raise GHVInputError(f"--{name} = {value:g}{unit} is outside the valid range [{lo:g}, {hi:g}]{unit}")


def _check(vehicle, key, flag, value, unit=""):
    """``value`` against ``vehicle.ranges[key]`` (unchecked where the vehicle gives no range)."""
    if key in vehicle.ranges:
        _in_range(flag, value, *vehicle.ranges[key], unit)


def _vehicle_args(p, earth=True):
    from ...vehicles import DEFAULT_VEHICLE
    p.add_argument("--vehicle", default=DEFAULT_VEHICLE,
                   help=f"vehicle: a built-in name (default {DEFAULT_VEHICLE}; see 'ghv signals --help') or "
                        "module:function or path/to/file.py:function returning a Model")
    if earth:
        p.add_argument("--earth", choices=("flat", "spherical"), default=None,
                       help="equations of motion: flat Earth (the default) or spherical rotating Earth "
                            "(level/climb, heading east at the equator: includes the centrifugal relief); "
                            "shorthand for --option eom=NAME")
    p.add_argument("--residuals", choices=("remove", "keep"), default=None,
                   help="zero-deflection residuals of the control fits (default remove); shorthand for "
                        "--option residuals=NAME")
    p.add_argument("--aero", metavar="FILE", default=None,
                   help="a coefficient file (e.g. written by 'ghv fit') as the aerodynamic database; shorthand "
                        "for --option aero=file:FILE")
    _propulsion_arg(p)
    _option_arg(p)


def _propulsion_arg(p):
    p.add_argument("--propulsion", metavar="NAME", default=None,
                   help="engine model by name (the vehicle lists its models when the name is not one of them); "
                        "shorthand for --option propulsion.model=NAME")


def _option_arg(p):
    p.add_argument("--option", metavar="KEY=VALUE", action="append", default=[], dest="vehicle_option",
                   help="an option of the vehicle's builder (repeatable; a dotted KEY sets a nested option, "
                        "e.g. propulsion.model=tm102610; VALUE is TOML or a bare word; docs/cli.md#vehicle-options)")


#: the documented shorthands of ``--option``: flag attribute -> (option path, value from the flag)
SHORTHANDS = {
    "earth": (("eom",), str),
    "eom": (("eom",), str),
    "residuals": (("residuals",), str),
    "tables": (("aero",), lambda on: "tables"),
    "aero": (("aero",), lambda f: f"file:{f}"),
    "propulsion": (("propulsion", "model"), str),
    "aero_calibration": (("calibration",), str),
}


def _vehicle_options(args):
    """The builder options the user set (only those: a vehicle refuses options it does not take):
    the shorthand flags (:data:`SHORTHANDS`) expanded, then each ``--option`` (the same option given
    twice with different values is refused)."""
    from ..vehicle_spec import parse_cli_option
    if getattr(args, "aero", None):
        if getattr(args, "tables", False):
            raise GHVInputError("--aero: give a coefficient file or --tables, not both")
        if not Path(args.aero).is_file():
            raise GHVInputError(f"--aero: no file {args.aero!r}")
    opts = {}
    for attr, (path, value) in SHORTHANDS.items():
        v = getattr(args, attr, None)
        if v:
            node = opts
            for part in path[:-1]:
                node = node.setdefault(part, {})
            node[path[-1]] = value(v)
    for text in getattr(args, "vehicle_option", None) or ():
        parse_cli_option(text, opts)
    return opts


def _model(args):
    """The vehicle the flags name; an option it refuses is reported at the flag that set it."""
    from ...vehicles import build
    from ..vehicle_spec import refused_option
    options = _vehicle_options(args)
    try:
        return build(args.vehicle, **options)
    except GHVInputError as exc:
        refused = refused_option(exc, options)
        if refused is None:
            raise
        raise GHVInputError(f"{_option_flag(args, refused[0])}: {refused[1]}") from None


def _option_flag(args, option):
    """The flag that set vehicle option ``option``: its shorthand if one was given, else ``--option``."""
    top = option.partition(".")[0]
    for attr, (path, _) in SHORTHANDS.items():
        if path[0] == top and getattr(args, attr, None):
            return "--" + attr.replace("_", "-")
    return f"--option {option}"


def _flag(signal):
    return "--" + signal.name.replace("_", "-")


def _edge_units(signal):
    """(unit at the command line, factor from the library unit, lower, upper): deg for an angle."""
    unit, f = edge_unit(signal)
    return unit, f, signal.lower * f, signal.upper * f


def _control_args(p, controls):
    """One flag a control (deg for an angle); not given: surfaces at 0, throttles at mid-range.  A
    control named like a flag the command already has (a point-mass model's ``alpha``: ``--alpha``)
    takes that flag's value (:func:`_controls_from_args`)."""
    g = p.add_argument_group("controls of the vehicle (not given: surfaces 0, throttles at mid-range)")
    for s in controls:
        if _flag(s) in p._option_string_actions:
            continue
        unit, _, lo, hi = _edge_units(s)
        g.add_argument(_flag(s), dest=f"control_{s.name}", type=_finite(s.name.replace("_", "-")), default=None,
                       metavar=unit.upper() if unit != "-" else "VALUE",
                       help=f"{s.description} [{unit}] ({lo:g} to {hi:g})")


def _controls_from_args(args, signals):
    """``{control: value in library units}`` from the control flags, each checked against its bounds."""
    values = {}
    for s in signals:
        v = getattr(args, f"control_{s.name}", getattr(args, s.name, None))
        if v is None:
            values[s.name] = 0.5 * (s.lower + s.upper) if s.role == "throttle" else 0.0
            continue
        unit, f, lo, hi = _edge_units(s)
        _in_range(s.name.replace("_", "-"), v, lo, hi, " deg" if unit == "deg" else "")
        values[s.name] = v / f
    return values


def _names(text):
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()]


#: the largest sweep run unless told otherwise (--allow-large): points of the grid
MAX_SWEEP_POINTS = 100_000


#: the largest Monte Carlo run unless told otherwise (--allow-large): samples
MAX_SAMPLES = 100_000


def _range(text, name, limit=MAX_SWEEP_POINTS):
    """``a,b,c`` or ``start:stop:step`` (the end point exact: the last point is ``stop`` when the steps
    reach it within rounding), at most ``limit`` values."""
    bad = GHVInputError(f"--{name}: {text!r} is not a list a,b,c or a range start:stop:step of finite numbers")
    try:
        parts = [float(v) for v in text.split(":" if ":" in text else ",") if v.strip() or ":" in text]
    except ValueError:
        raise bad from None
    if not parts or not all(math.isfinite(v) for v in parts):
        raise bad
    if ":" not in text:
        return parts
    if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
        raise bad
    a, b, step = parts
    span = (b - a) / step
    if span + 1 > limit:
        raise GHVInputError(f"--{name}: {text!r} has {span + 1:,.0f} values, more than the limit of {limit:,} "
                            "(a coarser step, or --allow-large)")
    n = int(math.floor(span + 1e-9)) + 1
    values = [a + i * step for i in range(n)]
    if abs(values[-1] - b) <= 1e-9 * max(1.0, abs(b)):
        values[-1] = b
    return values


def _altitudes(text):
    vals = [parse_length_ft(v.strip(), "--alt") for v in text.split(",") if v.strip()]
    if not vals:
        raise GHVInputError(f"--alt: {text!r} names no altitude")
    return vals

